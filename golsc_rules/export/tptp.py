"""TPTP FOF export (text only, no prover imported): the rules as a first-order Clark completion
(one `fof(def_N, axiom, ...)` per derived predicate, plus the sort axioms); with a scene, the
closure-equivalent ground completion over the scene's entities, which are pairwise distinct
(golsc_rules/export/encoding.py, docs/exports.md).

Names: a predicate written in CamelCase becomes a lower word by lower-casing its first letter
(`InPathOf` -> `inPathOf`, `MustYield` -> `mustYield`); the others are single-quoted as they
are (`'~CanSee'`, "CanSee reported false"; `'_unless_RW_008_1'`; `'MustReach@2'`, a stage of
a recursive atom). Entities are lower words (or quoted); variables are capitalised (`y_1` ->
`Y_1`).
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
from golsc_rules.ir.program import Lit, Program
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import Vocabulary

_CAMEL = re.compile(r"^[A-Z][A-Za-z0-9]*$")
_LOWER = re.compile(r"^[a-z][A-Za-z0-9_]*$")


def predicate(name: str) -> str:
    """`InPathOf` -> `inPathOf`; a name that is not CamelCase is single-quoted."""
    if _CAMEL.match(name):
        return name[0].lower() + name[1:]
    return _quote(name)


def constant(name: str) -> str:
    return name if _LOWER.match(name) else _quote(name)


def _quote(name: str) -> str:
    return "'" + name.replace("\\", "\\\\").replace("'", "\\'") + "'"


class _Vars:
    """Variable names of one formula: capitalised, kept distinct."""

    def __init__(self) -> None:
        self.names: dict[str, str] = {}

    def __call__(self, v: str) -> str:
        if v not in self.names:
            base = v[0].upper() + v[1:] if v[0].isalpha() else "V" + v
            name = base
            while name in self.names.values():
                name += "_"
            self.names[v] = name
        return self.names[v]


def export(program: Program, vocab: Vocabulary | None = None, scene: Scene | None = None
           ) -> str:
    """The rules (first-order completion), or the ground completion over `scene`."""
    if scene is not None:
        return ground_text(ground(program, scene), scene.path)
    return rules_text(program, vocab)


# ---- the rules: first-order completion ----------------------------------------------------
def rules_text(program: Program, vocab: Vocabulary | None) -> str:
    lines = ["% golsc-rules: the rules as TPTP FOF, the Clark completion of each derived",
             "% predicate (docs/exports.md). '~P' is \"P reported false\", '_unless_...' an",
             "% exception. Add a scene (its facts, closed world, distinct entities and domain",
             "% closure) and a conjecture to ask a prover."]
    if vocab is not None:
        lines += _sort_axioms(vocab)
    for i, d in enumerate(completion(program), 1):
        rules = rules_of(program, d.pred, [c.rule_id for c in d.cases])
        lines.append(f"% {d.pred}: {rules}")
        lines.append(f"fof(def_{i}, axiom, {_definition(d)}).")
    return "\n".join(lines) + "\n"


def _sort_axioms(vocab: Vocabulary) -> list[str]:
    out = []
    for i, sort in enumerate((s for s in vocab.sorts.values() if s.parent is not None), 1):
        sup = vocab.sort_predicate(sort.parent)  # type: ignore[arg-type]
        out.append(f"fof(sort_{i}, axiom, ![X]: ({predicate(sort.predicate)}(X) => "
                   f"{predicate(sup)}(X))).")
    for i, pair in enumerate(sorted(tuple(sorted(p)) for p in vocab.disjoint), 1):
        a, b = (predicate(vocab.sort_predicate(s)) for s in pair)
        out.append(f"fof(disjoint_{i}, axiom, ![X]: ~ ({a}(X) & {b}(X))).")
    return out


def _definition(d: Definition) -> str:
    names = _Vars()
    head = _app(predicate(d.pred), [names(p) for p in d.params])
    body = _or([_case(c, names) for c in d.cases])
    formula = f"({head} <=> {body})"
    if not d.params:
        return formula
    return f"![{','.join(names(p) for p in d.params)}]: {formula}"


def _case(c: Case, names: _Vars) -> str:
    parts = [f"{names(a)} = {names(b)}" for a, b in c.equal]
    parts += [_lit(b, names) for b in c.body]
    inner = _and(parts)
    if not c.local:
        return inner
    return f"(?[{','.join(names(v) for v in c.local)}]: {inner})"


def _lit(lit: Lit, names: _Vars) -> str:
    atom = _app(predicate(lit.name), [names(a) for a in lit.args])
    return f"~ {atom}" if lit.naf else atom


def _app(pred: str, args: Sequence[str]) -> str:
    return f"{pred}({','.join(args)})" if args else pred


def _and(parts: list[str]) -> str:
    if not parts:
        return "$true"
    return parts[0] if len(parts) == 1 else "(" + " & ".join(parts) + ")"


def _or(parts: list[str]) -> str:
    if not parts:
        return "$false"
    return parts[0] if len(parts) == 1 else "(" + " | ".join(parts) + ")"


# ---- over one scene: the ground completion ----------------------------------------------------
def atom(s: Symbol) -> str:
    """`mustYield(v1,v2)`; a stage of a recursive atom: `'MustReach@2'(n0,n1)`."""
    name = s.name if s.stage is None else f"{s.name}@{s.stage}"
    return _app(predicate(name), [constant(a) for a in s.args])


def ground_text(gp: GroundProgram, path: str) -> str:
    lines = [f"% golsc-rules: the rules grounded over the scene {path} (docs/exports.md).",
             "% Closure-equivalent: the only model is the closure. Scene atoms are closed world:",
             "% the reported ones are axioms below, the others are false and appear nowhere;",
             "% each derived atom holds iff one of its rule instances fires."]
    ents = [constant(e) for e in gp.entities]
    pairs = [f"{a} != {b}" for i, a in enumerate(ents) for b in ents[i + 1:]]
    if pairs:
        lines.append(f"fof(distinct_entities, axiom, {_and(pairs)}).")
    lines += [f"fof(fact_{i}, axiom, {atom(f)})." for i, f in enumerate(gp.facts, 1)]
    for i, d in enumerate(gp.defs, 1):
        lines.append(f"% {d.atom}: {', '.join(d.rule_ids) if d.rule_ids else 'no instance'}")
        lines.append(f"fof(def_{i}, axiom, {_ground_def(d)}).")
    return "\n".join(lines) + "\n"


def _ground_def(d: GroundDef) -> str:
    if not d.bodies:
        return f"~ {atom(d.atom)}"
    bodies = [_and([atom(s) if pos else f"~ {atom(s)}" for s, pos in b]) for b in d.bodies]
    return f"({atom(d.atom)} <=> {_or(bodies)})"
