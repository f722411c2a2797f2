"""ASP export (clingo syntax) of the lowered program and of scenes; never imports clingo.

Names: a program predicate becomes snake case (`InPathOf` -> `in_path_of`, `MustYield` ->
`must_yield`, `_unless_RW_008_1` -> `_unless_rw_008_1`); variables are capitalised (`y_1` ->
`Y_1`); entities stay as they are when they are plain clingo constants, else they become
strings. Exceptions use `not` (negation as failure). A reported-false observable uses clingo's
classical negation, `-in_path_of(p1, v1)`: it is a predicate of its own, exactly as in
docs/semantics.md, and clingo additionally rejects (no model) a scene stating both `p` and `-p`,
which the scene validator rejects too. `#show` lists the derived predicates except the
exception auxiliaries, so a model is the closure.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass

from golsc_rules.errors import GolscError, error
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Clause, Kind, Lit, Program, is_auxiliary
from golsc_rules.ir.scene import Scene

_CONSTANT = re.compile(r"^_*[a-z][A-Za-z0-9_']*$")
_KEYWORDS = frozenset({"not", "inf", "sup"})


def snake(name: str) -> str:
    """`InPathOf` -> `in_path_of`; `_unless_RW_008_1` -> `_unless_rw_008_1`."""
    lead = len(name) - len(name.lstrip("_"))
    body = re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", name[lead:]).lower()
    return "_" * lead + body


@dataclass(frozen=True)
class AspNames:
    """The ASP predicate of each program predicate (``P`` and ``~P`` share one), and back."""

    to_asp: dict[str, str]
    from_asp: dict[str, str]

    def atom(self, lit: Lit, ground: bool = False) -> str:
        pred = self.to_asp[lit.pred]
        args = [term(a) if ground else variable(a) for a in lit.args]
        text = pred + (f"({','.join(args)})" if args else "")
        if lit.kind is Kind.REPORTED_FALSE:
            text = "-" + text
        return ("not " if lit.naf else "") + text


def names(program: Program, extra: Iterable[str] = ()) -> AspNames:
    """ASP names of every predicate of the program (and `extra` ones); GolscError on a clash."""
    preds = dict.fromkeys([lit.pred for c in program.clauses for lit in (c.head, *c.body)]
                          + list(extra))
    to_asp: dict[str, str] = {}
    from_asp: dict[str, str] = {}
    for p in preds:
        asp = snake(p)
        if asp in from_asp and from_asp[asp] != p:
            raise GolscError(error("E140", f"predicates {from_asp[asp]} and {p} have the same "
                                   f"ASP name {asp}", None, "rename one of them"))
        to_asp[p], from_asp[asp] = asp, p
    return AspNames(to_asp, from_asp)


def variable(name: str) -> str:
    return name[:1].upper() + name[1:]


def term(entity: str) -> str:
    """An entity as a clingo term: a constant when it is one, else a string."""
    if _CONSTANT.match(entity) and entity not in _KEYWORDS:
        return entity
    return '"' + entity.replace("\\", "\\\\").replace('"', '\\"') + '"'


def clause_text(clause: Clause, n: AspNames) -> str:
    body = ", ".join(n.atom(b) for b in clause.body)
    return f"{n.atom(clause.head)} :- {body}." if body else f"{n.atom(clause.head)}."


def program_text(program: Program, n: AspNames | None = None, show: bool = True) -> str:
    """The program as clingo rules, one per clause, with the rule id as a comment."""
    n = n or names(program)
    lines = ["% golsc-rules: the lowered rule program (docs/semantics.md)"]
    for c in program.clauses:
        lines.append(f"{clause_text(c, n)}  % {c.rule_id}")
    if show:
        lines.append("#show.")  # nothing but the derived predicates below
        arity = {c.head.pred: len(c.head.args) for c in program.clauses}
        for pred in sorted(arity):
            if not is_auxiliary(pred):
                lines.append(f"#show {n.to_asp[pred]}/{arity[pred]}.")
    return "\n".join(lines) + "\n"


def facts_text(facts: Scene | Iterable[GroundLiteral], n: AspNames) -> str:
    """Scene facts as clingo facts; predicates the program does not use are left out."""
    lits = facts.facts if isinstance(facts, Scene) else facts
    out = []
    for f in lits:
        pred = n.to_asp.get(f.atom.pred)
        if pred is None:
            continue
        args = f"({','.join(term(a) for a in f.atom.args)})" if f.atom.args else ""
        out.append(("-" if f.negated else "") + pred + args + ".")
    return "\n".join(out) + ("\n" if out else "")


def export(program: Program, scene: Scene | None = None) -> str:
    """The program and, when given, the scene's facts, as one clingo file."""
    n = names(program, [f.atom.pred for f in scene.facts] if scene is not None else ())
    text = program_text(program, n)
    if scene is not None:
        text += f"% scene {scene.path}\n" + facts_text(scene, n)
    return text
