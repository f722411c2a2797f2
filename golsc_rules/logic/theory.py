"""What the encodings share and that needs no solver: the integrity constraints over
conclusions (declared and built in), sorts that can have no entity, and modal names."""

from __future__ import annotations

from dataclasses import dataclass, field

from golsc_rules.errors import Span
from golsc_rules.ir.formula import Modality
from golsc_rules.ir.program import Program
from golsc_rules.ir.vocabulary import Pattern, Vocabulary


@dataclass(frozen=True)
class Constraint:
    """Two conclusion patterns that never hold together (same values of their variables)."""

    left: Pattern
    right: Pattern
    builtin: bool = False
    span: Span | None = field(default=None, compare=False)

    @property
    def left_name(self) -> str:
        return pattern_name(self.left)

    @property
    def right_name(self) -> str:
        return pattern_name(self.right)

    def __str__(self) -> str:
        text = f"exclusive {pattern_text(self.left)}, {pattern_text(self.right)}"
        return text + (" (built in)" if self.builtin else "")


def pattern_name(p: Pattern) -> str:
    return p.pred if p.modality is None else p.modality.prefix + p.pred


def pattern_text(p: Pattern) -> str:
    atom = f"{p.pred}({', '.join(p.args)})"
    return atom if p.modality is None else f"{p.modality.words} {atom}"


_BUILTIN = ((Modality.MUST, Modality.MUST_NOT), (Modality.MAY, Modality.MUST_NOT))


def conclusion_exclusions(vocab: Vocabulary, used: set[str] | None = None
                          ) -> list[Constraint]:
    """Declared exclusions over modal atoms, then `must A`/`must not A` and `may A`/`must not
    A` for each action A; with `used` (derived predicate names), only those it can violate."""
    out = [Constraint(e.left, e.right, False, e.span) for e in vocab.exclusions
           if e.left.modality is not None and e.right.modality is not None]
    for p in vocab.predicates.values():
        if p.kind != "action":
            continue
        args = ("x", "y")[:p.arity]
        for a, b in _BUILTIN:
            out.append(Constraint(Pattern(a, p.name, args), Pattern(b, p.name, args), True))
    if used is None:
        return out
    return [c for c in out if c.left_name in used and c.right_name in used]


def derived_heads(program: Program) -> set[str]:
    """The derived predicates some clause concludes (auxiliaries excluded)."""
    return {c.head.pred for c in program.clauses if not c.head.hidden}


def empty_sorts(vocab: Vocabulary) -> set[str]:
    """Sorts declared disjoint from one of their ancestors: no entity can have them."""
    out = set()
    for s in vocab.sorts:
        anc = vocab.ancestors(s)
        if any(frozenset((s2, a)) in vocab.disjoint for s2 in anc for a in anc if s2 != a):
            out.add(s)
    return out
