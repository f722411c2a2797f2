"""IR rules: the checked logic of a rule, its citation, and where it was written."""

from __future__ import annotations

from dataclasses import dataclass, field

from golsc_rules.errors import Span
from golsc_rules.ir.formula import Formula, Modal, Modality


@dataclass(frozen=True)
class RuleLogic:
    """What a rule means: for all `variables`, BODY implies every head, unless the exception."""

    variables: tuple[str, ...]
    body: Formula
    heads: tuple[Modal, ...]
    unless: Formula | None = None

    @property
    def modalities(self) -> tuple[Modality, ...]:
        return tuple(dict.fromkeys(h.modality for h in self.heads))


@dataclass(frozen=True)
class Citation:
    handbook: str
    statutes: tuple[str, ...] = ()
    source: str | None = None
    note: str | None = None


@dataclass(frozen=True)
class Rule:
    """A checked corpus rule."""

    id: str
    title: str
    citation: Citation
    logic: RuleLogic
    sorts: tuple[tuple[str, str], ...] = ()  # variable -> inferred sort
    span: Span | None = field(default=None, compare=False)
    forms: tuple[str, ...] = ("fol",)  # which surface forms the file gives

    @property
    def section(self) -> str:
        return self.citation.handbook.split(" > ")[0]
