"""Syntax trees of rule files and formulas, as parsed, before any vocabulary check."""

from __future__ import annotations

from dataclasses import dataclass, field

from golsc_rules.errors import Span


@dataclass(frozen=True)
class Name:
    """A lower-case name: a variable in a rule, an entity in a fact."""

    text: str
    span: Span = field(compare=False)


@dataclass(frozen=True)
class AAtom:
    name: str
    args: tuple[Name, ...]
    span: Span = field(compare=False)
    name_span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class AModal:
    """A modal atom: `must A`, `must not A`, `may A`, `should A` (modality as its IR value)."""

    modality: str
    atom: AAtom
    span: Span = field(compare=False)


@dataclass(frozen=True)
class ANot:
    arg: AFormula
    span: Span = field(compare=False)


@dataclass(frozen=True)
class AAnd:
    args: tuple[AFormula, ...]
    span: Span = field(compare=False)


@dataclass(frozen=True)
class AOr:
    args: tuple[AFormula, ...]
    span: Span = field(compare=False)


@dataclass(frozen=True)
class AImplies:
    left: AFormula
    right: AFormula
    span: Span = field(compare=False)


@dataclass(frozen=True)
class AIff:
    left: AFormula
    right: AFormula
    span: Span = field(compare=False)


@dataclass(frozen=True)
class AQuant:
    kind: str  # "forall" or "exists"
    names: tuple[Name, ...]
    body: AFormula
    span: Span = field(compare=False)


AFormula = AAtom | AModal | ANot | AAnd | AOr | AImplies | AIff | AQuant


@dataclass(frozen=True)
class ARuleFormula:
    """A rule's formula as written, with its optional `unless` exception."""

    formula: AFormula
    unless: AFormula | None
    span: Span = field(compare=False)
    implicit_forall: bool = False  # English: every free name is universally quantified


@dataclass(frozen=True)
class AString:
    value: str
    span: Span = field(compare=False)

    @property
    def content_start(self) -> int:
        return self.span.start + 1


@dataclass(frozen=True)
class ARule:
    """One `rule` block of a rule file."""

    rule_id: str
    id_span: Span
    title: AString
    handbook: tuple[AString, ...]
    statutes: tuple[AString, ...]
    sources: tuple[AString, ...]
    notes: tuple[AString, ...]
    fol: tuple[ARuleFormula, ...]
    english: tuple[AString, ...]
    span: Span
    fol_text: tuple[str, ...] = ()
    field_order: tuple[str, ...] = ()


@dataclass(frozen=True)
class APriority:
    """One `priority A > B > (C, D)` declaration: its groups, highest first, each rule id with
    its span."""

    chain: tuple[tuple[tuple[str, Span], ...], ...]
    note: AString | None
    span: Span

    @property
    def groups(self) -> tuple[tuple[str, ...], ...]:
        return tuple(tuple(rid for rid, _ in g) for g in self.chain)

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(rid for g in self.chain for rid, _ in g)


@dataclass(frozen=True)
class Comment:
    text: str
    span: Span


@dataclass(frozen=True)
class AFile:
    path: str
    rules: tuple[ARule, ...]
    comments: tuple[Comment, ...]
    priorities: tuple[APriority, ...] = ()


@dataclass(frozen=True)
class ALiteral:
    """A ground literal: a fact, a goal, or a modal atom (`MustYield(v1, p1)`)."""

    atom: AAtom
    negated: bool
    modality: str | None
    span: Span = field(compare=False)
