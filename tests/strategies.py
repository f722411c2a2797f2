"""Hypothesis strategies: random well-formed rules over the test vocabulary (tests/conftest.py).

A generated rule comes with its FOL text (random operator spellings, optional redundant
parentheses and line breaks, minimal parentheses otherwise, so precedence is exercised) and the
IR the text must build. Every rule is well-formed: at most the two variables x and y, each used
with sorts that agree, every universal variable free in the body, exceptions over the body's
variables, negation only on observables.
"""

from __future__ import annotations

from dataclasses import dataclass

from hypothesis import strategies as st

from golsc_rules.ir import formula as F
from golsc_rules.ir.formula import Modality

# Predicates each variable may take, chosen so that no two of them clash in sort.
MONADIC = {
    "x": ("Stopped", "TurningLeft", "EmergencyMode", "Vehicle", "EmergencyVehicle", "RoadUser"),
    "y": ("Stopped", "TurningLeft", "Pedestrian", "RoadUser"),
}
DYADIC = ("InPathOf", "CanSee", "PathsCross")
ACTIONS = {"Yield": 2, "Stop": 1, "Proceed": 1, "Overtake": 2}

LEVEL = {F.Iff: 1, F.Implies: 2, F.Or: 3, F.And: 4}
AND = ("&", "and", "∧")
OR = ("|", "or", "∨")
NOT = ("~", "not ", "¬")
ARROW = ("->", "→")
IFF = ("<->", "↔")
WORDS = {Modality.MUST: "must", Modality.MUST_NOT: "must not", Modality.MAY: "may",
         Modality.SHOULD: "should"}


@dataclass(frozen=True)
class GenRule:
    text: str  # the FOL rule formula
    universal: tuple[str, ...]
    body: F.Formula
    heads: tuple[F.Modal, ...]
    unless: F.Formula | None
    arrows: bool  # -> or <-> in the body or the exception


def _flat(kind: type, parts: list[F.Formula]) -> F.Formula:
    out: list[F.Formula] = []
    for p in parts:
        out.extend(p.args if isinstance(p, kind) else (p,))  # type: ignore[attr-defined]
    return kind(tuple(out))


def free_vars(f: F.Formula, bound: frozenset[str] = frozenset()) -> set[str]:
    if isinstance(f, F.Atom):
        return {a for a in f.args if a not in bound}
    if isinstance(f, F.Exists):
        return free_vars(f.body, bound | {f.var})
    return set().union(*(free_vars(c, bound) for c in F.children(f))) if F.children(f) else set()


@st.composite
def atoms(draw, scope: tuple[str, ...]) -> F.Formula:
    """An observable atom over variables in scope."""
    if draw(st.booleans()):
        v = draw(st.sampled_from(scope))
        return F.Atom(draw(st.sampled_from(MONADIC[v])), (v,))
    return F.Atom(draw(st.sampled_from(DYADIC)),
                  (draw(st.sampled_from(scope)), draw(st.sampled_from(scope))))


@st.composite
def modal_atoms(draw, scope: tuple[str, ...]) -> F.Modal:
    pred = draw(st.sampled_from(sorted(ACTIONS)))
    args = tuple(draw(st.sampled_from(scope)) for _ in range(ACTIONS[pred]))
    return F.Modal(draw(st.sampled_from(list(Modality))), F.Atom(pred, args))


@st.composite
def leaves(draw, scope: tuple[str, ...], modal: bool) -> F.Formula:
    kind = draw(st.sampled_from(("atom", "atom", "not", "modal") if modal else ("atom", "not")))
    if kind == "modal":
        return draw(modal_atoms(scope))
    a = draw(atoms(scope))
    return F.Not(a) if kind == "not" else a


@st.composite
def formulas(draw, scope: tuple[str, ...], depth: int, arrows: bool, modal: bool = True
             ) -> F.Formula:
    """A random condition: and/or/not-of-observable trees, exists, modal atoms, -> and <->."""
    kinds = ["leaf"] if depth <= 0 else ["leaf", "and", "or", "and", "or", "exists"] + (
        ["implies", "iff"] if arrows else [])
    kind = draw(st.sampled_from(kinds))
    if kind == "leaf":
        return draw(leaves(scope, modal))
    if kind == "exists":
        var = draw(st.sampled_from(("x", "y")))
        inner = tuple(sorted(set(scope) | {var}))
        body = draw(formulas(inner, depth - 1, arrows, modal))
        if var not in free_vars(body):
            body = _flat(F.And, [body, draw(atoms((var,)))])
        return F.Exists(var, body)
    if kind in ("implies", "iff"):
        # a premise of '->' and both sides of '<->' are read negated: observables only
        left = draw(formulas(scope, depth - 1, arrows, False))
        right = draw(formulas(scope, depth - 1, arrows, modal and kind == "implies"))
        return F.Implies(left, right) if kind == "implies" else F.Iff(left, right)
    n = draw(st.integers(2, 3))
    parts = [draw(formulas(scope, depth - 1, arrows, modal)) for _ in range(n)]
    return _flat(F.And if kind == "and" else F.Or, parts)


# ---- printing FOL text with random spellings ----------------------------------------------------
@st.composite
def _space(draw) -> str:
    return draw(st.sampled_from((" ", " ", " ", "  ", "\n      ", "\n\t")))


def _atom_text(a: F.Atom) -> str:
    return f"{a.pred}({', '.join(a.args)})"


@st.composite
def modal_text(draw, m: F.Modal) -> str:
    if draw(st.booleans()):
        return m.modality.prefix + _atom_text(m.atom)
    if m.modality is Modality.MUST_NOT and draw(st.booleans()):
        return f"must {draw(st.sampled_from(('~', '¬')))}{_atom_text(m.atom)}"
    return f"{WORDS[m.modality]} {_atom_text(m.atom)}"


@st.composite
def text_of(draw, f: F.Formula) -> str:
    """FOL text of a formula; parentheses where precedence needs them, sometimes more."""
    if isinstance(f, F.Atom):
        out = _atom_text(f)
    elif isinstance(f, F.Modal):
        out = draw(modal_text(f))
    elif isinstance(f, F.Not):
        out = draw(st.sampled_from(NOT)) + draw(text_of(f.arg))
    elif isinstance(f, F.Exists):
        q = draw(st.sampled_from(("exists", "∃")))
        dot = draw(st.sampled_from((".", ":")))
        return f"({q} {f.var}{dot} {draw(text_of(f.body))})"
    elif isinstance(f, (F.And, F.Or)):
        level = LEVEL[type(f)]
        op = draw(st.sampled_from(AND if isinstance(f, F.And) else OR))
        parts = [draw(child(a, lambda lv: lv < level)) for a in f.args]
        sep = draw(_space()) + op + draw(_space())
        out = sep.join(parts)
    elif isinstance(f, F.Implies):
        out = (draw(child(f.left, lambda lv: lv <= 2)) + f" {draw(st.sampled_from(ARROW))} "
               + draw(child(f.right, lambda lv: lv < 2)))
    else:
        out = (draw(child(f.left, lambda lv: lv <= 1)) + f" {draw(st.sampled_from(IFF))} "
               + draw(child(f.right, lambda lv: lv <= 1)))
    return f"({out})" if draw(st.integers(0, 9)) == 0 else out


@st.composite
def child(draw, f: F.Formula, needs) -> str:
    text = draw(text_of(f))
    level = LEVEL.get(type(f), 9)
    return f"({text})" if needs(level) and not isinstance(f, F.Exists) else text


# ---- whole rules --------------------------------------------------------------------------------
@st.composite
def rules(draw, arrows: bool = True) -> GenRule:
    universal = draw(st.sampled_from((("x",), ("y",), ("x", "y"))))
    body = draw(formulas(universal, draw(st.integers(0, 3)), arrows))
    missing = [v for v in universal if v not in free_vars(body)]
    if missing:
        body = _flat(F.And, [body] + [draw(atoms((v,))) for v in missing])
    n = draw(st.integers(1, 2))
    heads = tuple(draw(modal_atoms(universal)) for _ in range(n))
    unless = None
    if draw(st.booleans()):
        unless = draw(formulas(universal, draw(st.integers(0, 2)), arrows))
    prefix_vars = draw(st.permutations(universal))
    q = draw(st.sampled_from(("forall", "∀")))
    dot = draw(st.sampled_from((".", ":")))
    body_text = draw(child(body, lambda lv: lv <= 2))
    head_sep = draw(st.sampled_from((" & ", " and ", " ∧ ")))
    head_text = head_sep.join(draw(modal_text(h)) for h in heads)
    text = (f"{q} {', '.join(prefix_vars)}{dot} {body_text}{draw(_space())}"
            f"{draw(st.sampled_from(ARROW))} {head_text}")
    if unless is not None:
        u = draw(text_of(unless))
        if isinstance(unless, F.Exists) and draw(st.booleans()):
            u = u[1:-1]  # a quantifier's scope runs to the end
        text += f"{draw(_space())}unless {u}"
    has_arrows = any(isinstance(n, (F.Implies, F.Iff))
                     for part in (body, unless) if part is not None for n in F.walk(part))
    return GenRule(text, universal, body, heads, unless, has_arrows)


# ---- rule files (for the formatter) -------------------------------------------------------------
@st.composite
def comments(draw) -> str:
    words = draw(st.lists(st.sampled_from(("note", "why", "(", ")", '"', "->", "x", "#", "é")),
                          max_size=4))
    return "#" + " ".join(words)


@st.composite
def rule_files(draw) -> str:
    """A whole .rules file: a few rules with shuffled fields, comments and odd whitespace."""
    out: list[str] = []
    ids = draw(st.lists(st.integers(1, 999), min_size=1, max_size=3, unique=True))
    for i in ids:
        if draw(st.booleans()):
            out.append(draw(comments()))
        out.append(f'rule TS-{i:03d} "Rule {i}"' + (f"  {draw(comments())}"
                                                     if draw(st.booleans()) else ""))
        fields = ['handbook "Right-of-way and intersections > Topic"']
        if draw(st.booleans()):
            fields.append('statute "CVC 21800(a)"')
        if draw(st.booleans()):
            fields.append('note "A note\n   over two lines"')
        fol = draw(rules()).text
        if "\n" in fol and draw(st.booleans()):
            fol = fol.replace("\n", f"  {draw(comments())}\n", 1)  # a comment inside the formula
        fields.append("fol " + fol)
        if draw(st.booleans()):
            fields.append('english "If x is stopped,   then\n  x must stop."')
        fields = draw(st.permutations(fields))
        for f in fields:
            indent = draw(st.sampled_from(("  ", "    ", "\t", "")))
            line = indent + f
            if draw(st.integers(0, 3)) == 0:
                line += "   " + draw(comments())
            out.append(line)
            if draw(st.integers(0, 4)) == 0:
                out.append("  " + draw(comments()))
        out.extend([""] * draw(st.integers(0, 2)))
    if draw(st.booleans()):
        out.append(draw(comments()))
    return "\n".join(out) + draw(st.sampled_from(("\n", "", "\n\n")))
