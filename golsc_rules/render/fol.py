"""IR -> canonical FOL text (ASCII operators, minimal parentheses)."""

from __future__ import annotations

from golsc_rules.ir import formula as F
from golsc_rules.ir.rules import RuleLogic

# Binding strength: a child binding more loosely than its parent needs parentheses.
_LEVEL = {F.Iff: 1, F.Implies: 2, F.Or: 3, F.And: 4}


def atom_text(a: F.Atom) -> str:
    return f"{a.pred}({', '.join(a.args)})"


def modal_text(m: F.Modal) -> str:
    return f"{m.modality.words} {atom_text(m.atom)}"


def formula_text(f: F.Formula) -> str:
    """A formula in canonical FOL."""
    if isinstance(f, F.Atom):
        return atom_text(f)
    if isinstance(f, F.Modal):
        return modal_text(f)
    if isinstance(f, F.Not):
        return "~" + _wrap(f.arg, 5)
    if isinstance(f, F.And):
        return " & ".join(_wrap(a, 4, strict=True) for a in f.args)
    if isinstance(f, F.Or):
        return " | ".join(_wrap(a, 3, strict=True) for a in f.args)
    if isinstance(f, F.Implies):
        return f"{_wrap(f.left, 2, strict=True)} -> {_wrap(f.right, 2)}"
    if isinstance(f, F.Iff):
        return f"{_wrap(f.left, 1, strict=True)} <-> {_wrap(f.right, 1, strict=True)}"
    return f"(exists {f.var}. {formula_text(f.body)})"


def _wrap(f: F.Formula, parent: int, strict: bool = False) -> str:
    level = _LEVEL.get(type(f), 6)
    text = formula_text(f)
    if isinstance(f, F.Exists):
        return text
    return f"({text})" if level < parent or (strict and level == parent) else text


def rule_text(logic: RuleLogic) -> str:
    """A whole rule formula: prefix, body, heads, exception."""
    heads = " & ".join(modal_text(h) for h in logic.heads)
    body = _wrap(logic.body, 2, strict=True)
    text = f"forall {', '.join(logic.variables)}. {body} -> {heads}"
    if logic.unless is not None:
        text += f" unless {_unless(logic.unless)}"
    return text


def _unless(f: F.Formula) -> str:
    if isinstance(f, F.Exists):
        return formula_text(f)[1:-1]
    return formula_text(f)
