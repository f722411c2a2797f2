"""SMT-LIB 2 export (text only, no solver imported): the rules as a first-order Clark
completion over an uninterpreted sort `Entity`; with a scene, the closure-equivalent ground
completion over the scene's entities (golsc_rules/export/encoding.py, docs/exports.md).

Names: a program predicate is an SMT-LIB symbol as it is (`InPathOf`, `~CanSee` for "reported
false", `MustYield`, `_unless_RW_008_1`); a ground atom is the quoted symbol of its text,
`|MustYield(v1, v2)|`, the text `golsc-rules closure` prints.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

from golsc_rules.export.encoding import (
    rules_of,
    Case,
    Definition,
    GroundDef,
    GroundProgram,
    Symbol,
    completion,
    ground,
)
from golsc_rules.ir.program import Kind, Lit, Program
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import Vocabulary

_SIMPLE = re.compile(r"^[A-Za-z~!@$%^&*_+=<>.?/-][A-Za-z0-9~!@$%^&*_+=<>.?/-]*$")
_RESERVED = frozenset({
    "_", "!", "as", "let", "exists", "forall", "match", "par", "and", "or", "not", "xor", "=>",
    "=", "ite", "distinct", "true", "false", "BINARY", "DECIMAL", "HEXADECIMAL", "NUMERAL",
    "STRING"})


def symbol(name: str) -> str:
    """A simple symbol when `name` is one (and not reserved or solver-reserved), else quoted."""
    if _SIMPLE.match(name) and name not in _RESERVED and name[0] not in "@.":
        return name
    return "|" + name + "|"


def export(program: Program, vocab: Vocabulary | None = None, scene: Scene | None = None
           ) -> str:
    """The rules (first-order completion), or the ground completion over `scene`."""
    if scene is not None:
        return ground_text(ground(program, scene), scene.path)
    return rules_text(program, vocab)


# ---- the rules: first-order completion ----------------------------------------------------
def rules_text(program: Program, vocab: Vocabulary | None) -> str:
    defs = completion(program)
    lines = ["; golsc-rules: the rules as SMT-LIB 2, the Clark completion of each derived",
             "; predicate over an uninterpreted sort (docs/exports.md). `~P` is \"P reported",
             "; false\", `_unless_...` an exception. Add a scene (its entities, their distinctness,",
             "; domain closure and each scene predicate closed world) and a query, then (check-sat).",
             "(set-logic UF)", "(declare-sort Entity 0)", "; scene predicates"]
    arity = _scene_arities(program, vocab)
    lines += [_declare(p, n) for p, n in sorted(arity.items())]
    if vocab is not None:
        lines += ["; sorts"] + list(_sort_axioms(vocab))
    lines.append("; derived predicates, lowest stratum first")
    lines += [_declare(d.pred, len(d.params)) for d in defs]
    for i, d in enumerate(defs, 1):
        rules = rules_of(program, d.pred, [c.rule_id for c in d.cases])
        lines.append(f"; {d.pred}: {rules}")
        lines.append(f"(assert (! {_definition(d)} :named def_{i}))")
    return "\n".join(lines) + "\n"


def _scene_arities(program: Program, vocab: Vocabulary | None) -> dict[str, int]:
    out = {lit.name: len(lit.args) for c in program.clauses for lit in c.body
           if lit.kind is not Kind.DERIVED}
    if vocab is not None:
        out.update((vocab.sort_predicate(s), 1) for s in vocab.sorts)
    return out


def _declare(pred: str, arity: int) -> str:
    return f"(declare-fun {symbol(pred)} ({' '.join(['Entity'] * arity)}) Bool)"


def _sort_axioms(vocab: Vocabulary) -> list[str]:
    out = []
    for sort in vocab.sorts.values():
        if sort.parent is not None:
            out.append(f"(assert (forall ((x Entity)) (=> ({symbol(sort.predicate)} x) "
                       f"({symbol(vocab.sort_predicate(sort.parent))} x))))")
    for pair in sorted(tuple(sorted(p)) for p in vocab.disjoint):
        a, b = (symbol(vocab.sort_predicate(s)) for s in pair)
        out.append(f"(assert (forall ((x Entity)) (not (and ({a} x) ({b} x)))))")
    return out


def _definition(d: Definition) -> str:
    head = _app(d.pred, d.params)
    body = _or([_case(c) for c in d.cases])
    if not d.params:
        return f"(= {head} {body})"
    binders = " ".join(f"({symbol(p)} Entity)" for p in d.params)
    return f"(forall ({binders}) (= {head} {body}))"


def _case(c: Case) -> str:
    parts = [f"(= {symbol(a)} {symbol(b)})" for a, b in c.equal]
    parts += [_lit(b) for b in c.body]
    inner = _and(parts)
    if not c.local:
        return inner
    binders = " ".join(f"({symbol(v)} Entity)" for v in c.local)
    return f"(exists ({binders}) {inner})"


def _lit(lit: Lit) -> str:
    atom = _app(lit.name, lit.args)
    return f"(not {atom})" if lit.naf else atom


def _app(pred: str, args: Sequence[str]) -> str:
    if not args:
        return symbol(pred)
    return f"({symbol(pred)} {' '.join(symbol(a) for a in args)})"


def _and(parts: list[str]) -> str:
    return "true" if not parts else parts[0] if len(parts) == 1 else f"(and {' '.join(parts)})"


def _or(parts: list[str]) -> str:
    return "false" if not parts else parts[0] if len(parts) == 1 else f"(or {' '.join(parts)})"


# ---- over one scene: the ground completion ----------------------------------------------------
def atom(s: Symbol) -> str:
    """The quoted symbol of a ground atom: `|MustYield(v1, v2)|`, `|MustReach(n0, n1)@2|`."""
    return "|" + str(s) + "|"


def ground_text(gp: GroundProgram, path: str) -> str:
    lines = [f"; golsc-rules: the rules grounded over the scene {path} (docs/exports.md).",
             "; Closure-equivalent: the only model is the closure. Scene atoms are closed world:",
             "; the reported ones are asserted below, the others are false and appear nowhere;",
             "; each derived atom holds iff one of its rule instances fires.",
             "(set-logic QF_UF)", "; scene facts"]
    for f in gp.facts:
        lines += [f"(declare-const {atom(f)} Bool)", f"(assert {atom(f)})"]
    lines.append("; derived atoms (exception auxiliaries and stages of recursive atoms too)")
    declared = dict.fromkeys(d.atom for d in gp.defs)
    lines += [f"(declare-const {atom(s)} Bool)" for s in declared]
    for d in gp.defs:
        lines.append(f"; {d.atom}: {', '.join(d.rule_ids) if d.rule_ids else 'no instance'}")
        lines.append(_ground_def(d))
    lines.append("(check-sat)")
    return "\n".join(lines) + "\n"


def _ground_def(d: GroundDef) -> str:
    if not d.bodies:
        return f"(assert (not {atom(d.atom)}))"
    bodies = [_and([atom(s) if pos else f"(not {atom(s)})" for s, pos in b]) for b in d.bodies]
    return f"(assert (= {atom(d.atom)} {_or(bodies)}))"
