"""IR formulas: atoms over checked predicates, modal atoms, connectives and `exists`."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from golsc_rules.errors import Span


class Modality(str, Enum):
    """The deontic modality of a conclusion."""

    MUST = "must"
    MUST_NOT = "must_not"
    MAY = "may"
    SHOULD = "should"

    @property
    def words(self) -> str:
        return {"must": "must", "must_not": "must not", "may": "may", "should": "should"}[self.value]

    @property
    def prefix(self) -> str:
        """The name prefix of derived ground atoms: MustYield, MustNotOvertake, ..."""
        return {"must": "Must", "must_not": "MustNot", "may": "May", "should": "Should"}[self.value]


MODAL_PREFIXES = tuple(sorted(((m.prefix, m) for m in Modality), key=lambda p: -len(p[0])))


@dataclass(frozen=True)
class Atom:
    pred: str
    args: tuple[str, ...]
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Modal:
    modality: Modality
    atom: Atom
    span: Span | None = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        return self.modality.prefix + self.atom.pred


@dataclass(frozen=True)
class Not:
    arg: Formula
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class And:
    args: tuple[Formula, ...]
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Or:
    args: tuple[Formula, ...]
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Implies:
    left: Formula
    right: Formula
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Iff:
    left: Formula
    right: Formula
    span: Span | None = field(default=None, compare=False, repr=False)


@dataclass(frozen=True)
class Exists:
    var: str
    body: Formula
    span: Span | None = field(default=None, compare=False, repr=False)


Formula = Atom | Modal | Not | And | Or | Implies | Iff | Exists


def children(f: Formula) -> tuple[Formula, ...]:
    """Direct subformulas."""
    if isinstance(f, (And, Or)):
        return f.args
    if isinstance(f, (Implies, Iff)):
        return (f.left, f.right)
    if isinstance(f, Not):
        return (f.arg,)
    if isinstance(f, Exists):
        return (f.body,)
    if isinstance(f, Modal):
        return (f.atom,)
    return ()


def walk(f: Formula) -> list[Formula]:
    """Every subformula, pre-order, iteratively (formulas can be deep)."""
    out: list[Formula] = []
    stack = [f]
    while stack:
        node = stack.pop()
        out.append(node)
        stack.extend(reversed(children(node)))
    return out


def atoms(f: Formula) -> list[Atom]:
    """Every atom, including those under a modality, in order."""
    return [n for n in walk(f) if isinstance(n, Atom)]


def variables(f: Formula) -> list[str]:
    """Every variable in order of first occurrence, bound or not."""
    seen: dict[str, None] = {}
    for node in walk(f):
        if isinstance(node, Exists):
            seen.setdefault(node.var)
        elif isinstance(node, Atom):
            for a in node.args:
                seen.setdefault(a)
    return list(seen)
