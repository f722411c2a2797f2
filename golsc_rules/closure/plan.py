"""Join plans for one clause, compiled to Python functions with hash-index lookups.

A plan starts from one positive body literal, the *driver*, iterated over a relation or over a
delta (semi-naive evaluation); each later step binds variables through a hash index on the bound
argument positions, or tests a ground literal (``in`` a relation, or ``not in`` for negation as
failure). Steps are ordered greedily: tests as soon as their variables are bound, then the
literal with the fewest unbound variables, preferring non-sort predicates (they are smaller).

Relations are dicts keyed by the argument value (arity 1), a tuple (arity 2 and more) or ``()``
(arity 0). A derived relation maps each atom to its derivation ``(clause index, values of the
clause variables)``, or to the clause index alone when the head holds every clause variable
(the atom's values are the values; no tuple per atom). An index ``(pred, positions)`` maps the values at those positions (a value,
or a tuple when there are several) to the list of the values at the other positions.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass

from golsc_rules.ir.program import Clause, Lit

# (relations, index getter, driver keys, clause index) -> new head keys
ClauseFn = Callable[..., list]
Index = tuple[str, tuple[int, ...]]


@dataclass(frozen=True)
class Plan:
    """A compiled join plan: its function, the indexes it reads, its source (for debugging)."""

    fn: ClauseFn
    indexes: tuple[Index, ...]
    source: str


def key_expr(names: list[str]) -> str:
    """The dict key of a tuple of values: the value itself for one, a tuple otherwise."""
    if len(names) == 1:
        return names[0]
    return "(" + ", ".join(names) + ")"


class _Gen:
    """Source of one plan function, built line by line."""

    def __init__(self, clause: Clause) -> None:
        self.clause = clause
        self.var = {v: f"v{i}" for i, v in enumerate(clause.variables)}
        self.bound: set[str] = set()
        self.lines: list[str] = []
        self.depth = 1
        self.preamble: list[str] = []
        self.indexes: list[Index] = []
        self.tmp = 0

    def emit(self, line: str) -> None:
        self.lines.append("    " * self.depth + line)

    def rel(self, lit: Lit) -> str:
        name = f"r_{len(self.preamble)}"
        self.preamble.append(f"    {name} = R.get({lit.name!r}, EMPTY)")
        return name

    def index(self, lit: Lit, positions: tuple[int, ...]) -> str:
        name = f"i_{len(self.preamble)}"
        self.preamble.append(f"    {name} = I({lit.name!r}, {positions!r})")
        self.indexes.append((lit.name, positions))
        return name

    def pattern(self, args: list[str]) -> tuple[str, list[str]]:
        """Unpack target for values of `args`, binding free ones; equality tests for repeats."""
        targets, tests, seen = [], [], {}
        for a in args:
            if a in self.bound or a in seen:
                t = f"t{self.tmp}"
                self.tmp += 1
                targets.append(t)
                tests.append(f"{t} == {self.var[a] if a in self.bound else seen[a]}")
            else:
                seen[a] = self.var[a]
                targets.append(self.var[a])
        self.bound.update(seen)
        target = targets[0] if len(targets) == 1 else ", ".join(targets) or "_"
        return target, tests

    def loop(self, source: str, args: list[str]) -> None:
        target, tests = self.pattern(args)
        self.emit(f"for {target} in {source}:")
        self.depth += 1
        if tests:
            self.test(tests)

    def test(self, conds: list[str]) -> None:
        self.emit(f"if {' and '.join(conds)}:")
        self.depth += 1

    def ground_key(self, lit: Lit) -> str:
        return key_expr([self.var[a] for a in lit.args]) if lit.args else "()"


def _unbound(lit: Lit, bound: set[str]) -> int:
    return len({a for a in lit.args if a not in bound})


def _order(rest: list[Lit], bound: set[str], big: Collection[str]) -> list[Lit]:
    """Greedy join order of the non-driver literals."""
    out, todo, bound = [], list(rest), set(bound)
    while todo:
        ready = [lit for lit in todo if _unbound(lit, bound) == 0]
        if ready:
            pick = ready[0]
        else:
            candidates = [lit for lit in todo if not lit.naf]
            pick = min(candidates, key=lambda lit: (
                _unbound(lit, bound) == len(set(lit.args)), _unbound(lit, bound),
                lit.name in big, todo.index(lit)))
        todo.remove(pick)
        out.append(pick)
        bound.update(pick.args)
    return out


def compile_plan(clause: Clause, index: int, driver: int, big: Collection[str] = ()) -> Plan:
    """Compile the clause's join, driven by body literal number `driver` (a positive one)."""
    g = _Gen(clause)
    first = clause.body[driver]
    g.loop("D", list(first.args))
    rest = [lit for i, lit in enumerate(clause.body) if i != driver]
    steps = _order(rest, g.bound, big)
    pending: list[str] = []
    for lit in steps:
        if all(a in g.bound for a in lit.args):
            pending.append(f"{g.ground_key(lit)} {'not in' if lit.naf else 'in'} {g.rel(lit)}")
            continue
        if pending:
            g.test(pending)
            pending = []
        positions = tuple(i for i, a in enumerate(lit.args) if a in g.bound)
        free = [a for a in lit.args if a not in g.bound]
        if positions:
            bound_key = key_expr([g.var[lit.args[i]] for i in positions])
            g.loop(f"{g.index(lit, positions)}.get({bound_key}, ())", free)
        elif lit.name == clause.head.name:  # the plan adds to this relation: scan a copy
            g.loop(f"list({g.rel(lit)})", free)
        else:
            g.loop(g.rel(lit), free)
    if pending:
        g.test(pending)
    head = g.ground_key(clause.head)
    values = key_expr([g.var[v] for v in clause.variables]) if len(clause.variables) != 1 \
        else f"({g.var[clause.variables[0]]},)"
    if set(clause.variables) <= set(clause.head.args):
        values = "ci"  # the head's values give the derivation: no tuple per atom
    else:
        values = f"(ci, {values})"
    g.emit(f"k = {head}")
    g.emit("if k not in H:")
    g.emit(f"    H[k] = {values}")
    g.emit("    new.append(k)")
    src = "\n".join([
        "def plan(R, I, D, ci):",
        f"    H = R[{clause.head.name!r}]",
        "    new = []",
        *g.preamble,
        *g.lines,
        "    return new",
    ])
    scope: dict[str, object] = {"EMPTY": {}}
    exec(compile(src, f"<plan {clause.rule_id} #{index}/{driver}>", "exec"), scope)
    return Plan(scope["plan"], tuple(g.indexes), src)  # type: ignore[arg-type]
