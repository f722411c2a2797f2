"""Ground facts and goals: literals over entities, checked through the vocabulary.

Facts come from FOL literal lists (`Pedestrian(p1), ~CanSee(v1, p1)`) or from English fact
sentences (`p1 is a pedestrian. it is not the case that v1 can see p1.`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.ir import formula as F
from golsc_rules.ir.formula import Modality
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.syntax import ast


@dataclass(frozen=True)
class GroundLiteral:
    """A ground atom, possibly negated (explicit negation) or under a modality (a goal)."""

    atom: F.Atom
    negated: bool = False
    modality: Modality | None = None
    span: Span | None = field(default=None, compare=False)

    def __str__(self) -> str:
        text = f"{self.atom.pred}({', '.join(self.atom.args)})"
        if self.modality is not None:
            return self.modality.prefix + text
        return ("~" if self.negated else "") + text


def from_fol(lits: tuple[ast.ALiteral, ...], vocab: Vocabulary
             ) -> tuple[tuple[GroundLiteral, ...], list[Diagnostic]]:
    """Check FOL literals; a modal literal may be written `must Yield(a, b)` or `MustYield(a, b)`."""
    out, diags = [], []
    for lit in lits:
        try:
            out.append(_literal(lit.atom, lit.negated, lit.modality, lit.span, vocab))
        except GolscError as exc:
            diags.extend(exc.diagnostics)
    return tuple(out), diags


def from_english(nodes: tuple[ast.AFormula, ...], vocab: Vocabulary
                 ) -> tuple[tuple[GroundLiteral, ...], list[Diagnostic]]:
    """Check English fact sentences (each a literal, or a sort phrase with its subject)."""
    out, diags = [], []
    for node in nodes:
        parts = node.args if isinstance(node, ast.AAnd) else (node,)
        for part in parts:
            try:
                out.append(_node(part, vocab))
            except GolscError as exc:
                diags.extend(exc.diagnostics)
    return tuple(out), diags


def _node(node: ast.AFormula, vocab: Vocabulary) -> GroundLiteral:
    if isinstance(node, ast.ANot) and isinstance(node.arg, ast.AAtom):
        return _literal(node.arg, True, None, node.span, vocab)
    if isinstance(node, ast.AModal):
        return _literal(node.atom, False, node.modality, node.span, vocab)
    if isinstance(node, ast.AAtom):
        return _literal(node, False, None, node.span, vocab)
    raise GolscError(error("E120", "a fact is one literal", node.span,  # type: ignore[union-attr]
                           "write one fact a sentence"))


def _literal(a: ast.AAtom, negated: bool, modality: str | None, span: Span,
             vocab: Vocabulary) -> GroundLiteral:
    name, mod = a.name, Modality(modality) if modality else None
    if mod is None and name not in vocab.predicates:
        split = vocab.split_modal_name(name)
        if split is not None:
            mod, name = split
    atom = vocab.atom(name, tuple(n.text for n in a.args), a.name_span or a.span)
    if mod is not None and vocab.predicates[name].observable:
        raise GolscError(error("V204", f"'{name}' is observable: it takes no modality", span,
                               "write the fact without must/may/should"))
    if mod is not None and negated:
        raise GolscError(error("E120", "a modal goal cannot be negated", span,
                               "ask for the goal itself"))
    return GroundLiteral(atom, negated, mod, span)
