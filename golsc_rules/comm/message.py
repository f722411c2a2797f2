"""Messages: atoms as the closure prints them, and their length in bits by one fixed code.

The code [choice]: an atom is a sign bit, a predicate id and one entity id per argument, each
id a fixed-length binary index: ceil(log2(P)) bits for P predicate ids (the vocabulary's
observable predicates, and every modal name an action can take: must, must not, should, may),
ceil(log2(N)) bits for the N entities of the round. A message's length is the sum over its
atoms (no header: the budget is counted in atoms, the bits are reported).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Kind, Lit
from golsc_rules.ir.vocabulary import Vocabulary

MODALITIES = 4  # must, must not, should, may


@dataclass(frozen=True)
class Code:
    """Fixed-length ids: bits per predicate id and per entity id."""

    predicate_bits: int
    entity_bits: int

    def bits(self, atom: Lit) -> int:
        """The length of one atom: sign, predicate id, one entity id per argument."""
        return 1 + self.predicate_bits + self.entity_bits * len(atom.args)

    def length(self, atoms: tuple[Lit, ...] | list[Lit]) -> int:
        return sum(self.bits(a) for a in atoms)


def code_for(vocab: Vocabulary, entities: int) -> Code:
    """The code of a round with `entities` entities over the vocabulary."""
    observable = sum(1 for p in vocab.predicates.values() if p.observable)
    actions = sum(1 for p in vocab.predicates.values() if not p.observable)
    ids = observable + MODALITIES * actions
    return Code(max(1, math.ceil(math.log2(ids))), max(1, math.ceil(math.log2(max(entities, 2)))))


def as_lit(f: GroundLiteral | Lit) -> Lit:
    """A scene literal as a program literal (``~P`` for a reported-false observable)."""
    if isinstance(f, Lit):
        return f
    kind = Kind.REPORTED_FALSE if f.negated else Kind.OBSERVABLE
    return Lit(f.atom.pred, f.atom.args, kind)


def atom_text(atom: Lit) -> str:
    """The atom as the closure prints it: ``MustYield(v1, p1)``, ``~CanSee(v2, p1)``."""
    return f"{atom.name}({', '.join(atom.args)})"


def sort_key(atom: Lit) -> tuple[str, tuple[str, ...], bool]:
    """The fixed order of atoms (ties in every encoder break by it)."""
    return atom.pred, atom.args, atom.kind is Kind.REPORTED_FALSE
