"""Join plans for one clause, compiled to Python functions with hash-index lookups, or run by
an interpreter of the same steps (`interpret_plan`: no compiling, slower per atom).

A plan starts from one positive body literal, the *driver*, iterated over a relation or over a
delta (semi-naive evaluation); each later step binds variables through a hash index on the bound
argument positions, or tests a ground literal (``in`` a relation, or ``not in`` for negation as
failure). Steps are ordered greedily: tests as soon as their variables are bound, then the
literal with the fewest unbound variables, preferring non-sort predicates (they are smaller).

Relations are dicts keyed by the argument value (arity 1), a tuple (arity 2 and more) or ``()``
(arity 0). A derived relation maps each atom to its derivation ``(clause index, values of the
clause variables)``, or to the clause index alone when the head holds every clause variable
(the atom's values are then the values: no tuple per atom). An index ``(pred, positions)`` maps
the values at those positions (a value, or a tuple when there are several) to the list of the
values at the other positions.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from operator import itemgetter

from golsc_rules.ir.program import Clause, Lit

# (relations, index getter, driver keys, clause index) -> new head keys
ClauseFn = Callable[..., list]
Index = tuple[str, tuple[int, ...]]


@dataclass(frozen=True)
class Plan:
    """A join plan: its function, the indexes it reads, its source (for debugging; empty for an
    interpreted plan)."""

    fn: ClauseFn
    indexes: tuple[Index, ...]
    source: str


def key_expr(names: list[str]) -> str:
    """The dict key of a tuple of values: the value itself for one, a tuple otherwise."""
    if len(names) == 1:
        return names[0]
    return "(" + ", ".join(names) + ")"


# The steps of a plan, as data: the interpreter (`_interpreted`) runs exactly the loops and
# tests of the generated source, in the same order, so both keep the same first derivation.
# A source is ("D",), ("rel", slot, copy) or ("index", slot, bound variable numbers); a slot is
# a preamble entry (a relation or an index fetched once per call).
_Source = tuple
# ("loop", source, variable number or -1 per element component, [(component, variable)]),
# ("test", [(slot, key variable numbers, negated)]) or ("emit", head variables, keep values)
_Op = tuple


class _Gen:
    """Source of one plan function, built line by line, and the same steps as data."""

    def __init__(self, clause: Clause, text: bool = True) -> None:
        self.clause = clause
        self.variables = clause.variables
        self.num = {v: i for i, v in enumerate(self.variables)}
        self.var = {v: f"v{i}" for v, i in self.num.items()} if text else \
            dict.fromkeys(self.num, "")  # names only for the source
        self.bound: set[str] = set()
        self.text = text  # False: the steps as data only (`interpret_plan`)
        self.lines: list[str] = []
        self.depth = 1
        self.preamble: list[str] = []
        self.slots: list[tuple[str, str, tuple[int, ...]]] = []  # ("rel" | "index", pred, pos)
        self.ops: list[_Op] = []
        self.indexes: list[Index] = []
        self.tmp = 0

    def emit(self, line: str) -> None:
        if self.text:
            self.lines.append("    " * self.depth + line)

    def rel(self, lit: Lit) -> str:
        self.slots.append(("rel", lit.name, ()))
        if not self.text:
            return ""
        name = f"r_{len(self.preamble)}"
        self.preamble.append(f"    {name} = R.get({lit.name!r}, EMPTY)")
        return name

    def index(self, lit: Lit, positions: tuple[int, ...]) -> str:
        self.slots.append(("index", lit.name, positions))
        if not self.text:
            return ""
        name = f"i_{len(self.preamble)}"
        self.preamble.append(f"    {name} = I({lit.name!r}, {positions!r})")
        self.indexes.append((lit.name, positions))
        return name

    def pattern(self, args: list[str]) -> tuple[str, list[str], list[int], list[tuple[int, int]]]:
        """Unpack target for values of `args`, binding free ones; equality tests for repeats.
        Also as data: the variable bound by each component (-1: a test) and the tests."""
        targets: list[str] = []
        tests: list[str] = []
        seen: dict[str, str] = {}
        numbers: list[int] = []
        checks: list[tuple[int, int]] = []
        for k, a in enumerate(args):
            if a in self.bound or a in seen:
                t = f"t{self.tmp}"
                self.tmp += 1
                targets.append(t)
                tests.append(f"{t} == {self.var[a] if a in self.bound else seen[a]}")
                numbers.append(-1)
                checks.append((k, self.num[a]))
            else:
                seen[a] = self.var[a]
                targets.append(self.var[a])
                numbers.append(self.num[a])
        self.bound.update(seen)
        target = targets[0] if len(targets) == 1 else ", ".join(targets) or "_"
        return target, tests, numbers, checks

    def loop(self, source: str, args: list[str], src: _Source) -> None:
        target, tests, numbers, checks = self.pattern(args)
        self.ops.append(("loop", src, tuple(numbers), tuple(checks)))
        if self.text:
            self.emit(f"for {target} in {source}:")
            self.depth += 1
            if tests:
                self.emit(f"if {' and '.join(tests)}:")
                self.depth += 1

    def test(self, conds: list[str], data: list[tuple[int, tuple[int, ...], bool]]) -> None:
        self.ops.append(("test", tuple(data)))
        if self.text:
            self.emit(f"if {' and '.join(conds)}:")
            self.depth += 1

    def ground_key(self, lit: Lit) -> str:
        return key_expr([self.var[a] for a in lit.args]) if lit.args else "()"


def _order(rest: list[Lit], bound: set[str], big: Collection[str]) -> list[Lit]:
    """Greedy join order of the non-driver literals: a literal whose variables are all bound
    first (a test), else the positive one with the smallest (no variable bound yet, unbound
    variables, a sort predicate, position)."""
    out: list[Lit] = []
    todo, bound = list(rest), set(bound)
    while todo:
        pick = next((lit for lit in todo if bound.issuperset(lit.args)), None)
        if pick is None:
            best = None
            for k, lit in enumerate(todo):
                if lit.naf:
                    continue
                own = set(lit.args)
                unbound = len(own - bound)
                key = (unbound == len(own), unbound, lit.name in big, k)
                if best is None or key < best:
                    best, pick = key, lit
        todo.remove(pick)  # type: ignore[arg-type]
        out.append(pick)  # type: ignore[arg-type]
        bound.update(pick.args)  # type: ignore[union-attr]
    return out


def _generate(clause: Clause, driver: int, big: Collection[str], text: bool = True) -> _Gen:
    """The plan's steps (source and data), driven by body literal number `driver`."""
    g = _Gen(clause, text)
    first = clause.body[driver]
    g.loop("D", list(first.args), ("D",))
    rest = [lit for i, lit in enumerate(clause.body) if i != driver]
    steps = _order(rest, g.bound, big)
    pending: list[str] = []
    data: list[tuple[int, tuple[int, ...], bool]] = []
    num = g.num.__getitem__
    for lit in steps:
        if g.bound.issuperset(lit.args):
            rel = g.rel(lit)
            if text:
                pending.append(f"{g.ground_key(lit)} {'not in' if lit.naf else 'in'} {rel}")
            data.append((len(g.slots) - 1, tuple(map(num, lit.args)), lit.naf))
            continue
        if data:
            g.test(pending, data)
            pending, data = [], []
        bound = g.bound
        positions = tuple(i for i, a in enumerate(lit.args) if a in bound)
        free = [a for a in lit.args if a not in bound]
        if positions:
            name = g.index(lit, positions)
            source = f"{name}.get({key_expr([g.var[lit.args[i]] for i in positions])}, ())" \
                if text else ""
            g.loop(source, free,
                   ("index", len(g.slots) - 1, tuple(g.num[lit.args[i]] for i in positions)))
        elif lit.name == clause.head.name:  # the plan adds to this relation: scan a copy
            g.loop(f"list({g.rel(lit)})", free, ("rel", len(g.slots) - 1, True))
        else:
            g.loop(g.rel(lit), free, ("rel", len(g.slots) - 1, False))
    if data:
        g.test(pending, data)
    keep = not set(clause.head.args).issuperset(g.variables)
    g.ops.append(("emit", tuple(map(num, clause.head.args)), keep))
    if text:
        _emit_head(g, keep)
    return g


def _emit_head(g: _Gen, keep: bool) -> None:
    variables = g.variables
    values = key_expr([g.var[v] for v in variables]) if len(variables) != 1 \
        else f"({g.var[variables[0]]},)"
    # when the head holds every variable, its values give the derivation: no tuple per atom
    values = f"(ci, {values})" if keep else "ci"
    g.emit(f"k = {g.ground_key(g.clause.head)}")
    g.emit("if k not in H:")
    g.emit(f"    H[k] = {values}")
    g.emit("    new.append(k)")


def _source(g: _Gen) -> str:
    return "\n".join([
        "def plan(R, I, D, ci):",
        f"    H = R[{g.clause.head.name!r}]",
        "    new = []",
        *g.preamble,
        *g.lines,
        "    return new",
    ])


_MEMO = "_closure_plans"  # the key of the plans kept in a clause's __dict__


def _memo(clause: Clause) -> dict:
    """The plans made for a clause, kept on it (frozen, and shared by the programs that lower
    the same rules: `ir.program`'s cache); a plan depends only on its clause and arguments."""
    found = clause.__dict__.get(_MEMO)
    if found is None:
        found = clause.__dict__[_MEMO] = {}  # not a field: equality and repr ignore it
    return found


def compile_plan(clause: Clause, index: int, driver: int, big: Collection[str] = ()) -> Plan:
    """Compile the clause's join, driven by body literal number `driver` (a positive one)."""
    memo = _memo(clause)
    key = ("compiled", index, driver, big)
    found = memo.get(key)
    if found is None:
        found = memo[key] = _compile(clause, index, driver, big)
    return found


def compiled_if_made(clause: Clause, index: int, driver: int, big: Collection[str] = ()
                     ) -> Plan | None:
    """The compiled plan, if one was made for this clause before (by any engine)."""
    return _memo(clause).get(("compiled", index, driver, big))


def _compile(clause: Clause, index: int, driver: int, big: Collection[str]) -> Plan:
    g = _generate(clause, driver, big)
    src = _source(g)
    scope: dict[str, object] = {"EMPTY": {}}
    # our own generated source, from the lowered program only
    exec(compile(src, f"<plan {clause.rule_id} #{index}/{driver}>", "exec"), scope)  # noqa: S102
    return Plan(scope["plan"], tuple(g.indexes), src)  # type: ignore[arg-type]


def interpret_plan(clause: Clause, index: int, driver: int, big: Collection[str] = ()) -> Plan:
    """The same join as `compile_plan`, run by an interpreter of its steps: slower per atom,
    but ready at once (Python's compiler takes ~0.1 ms a plan, more than a small scene needs).
    Same loops in the same order: the same atoms with the same derivations."""
    memo = _memo(clause)
    key = ("interpreted", driver, big)
    found = memo.get(key)
    if found is None:
        ops, slots, n = _steps(clause, driver, big)
        found = memo[key] = Plan(_interpreted(ops, slots, clause.head.name, n), (), "")
    return found


def _steps(clause: Clause, driver: int, big: Collection[str]
           ) -> tuple[list[_Op], list[tuple[str, str, tuple[int, ...]]], int]:
    """The steps `_generate` makes (ops, slots, number of variables), without the source:
    what the interpreter needs, in the first closure that runs the plan, made the cheap way.
    `_generate(..., text=True)` gives the same steps (tests/test_closure.py checks it)."""
    variables = clause.variables
    num = {v: i for i, v in enumerate(variables)}
    at = num.__getitem__
    bound: set[str] = set()
    slots: list[tuple[str, str, tuple[int, ...]]] = []
    ops: list[_Op] = []

    def loop(args: list[str] | tuple[str, ...], src: _Source) -> None:
        numbers, checks, seen = [], [], set()
        for k, a in enumerate(args):
            if a in bound or a in seen:
                numbers.append(-1)
                checks.append((k, num[a]))
            else:
                seen.add(a)
                numbers.append(num[a])
        bound.update(seen)
        ops.append(("loop", src, tuple(numbers), tuple(checks)))

    body, head = clause.body, clause.head
    loop(body[driver].args, ("D",))
    data: list[tuple[int, tuple[int, ...], bool]] = []
    for lit in _order([lit for i, lit in enumerate(body) if i != driver], bound, big):
        args, name = lit.args, lit.name
        if bound.issuperset(args):
            slots.append(("rel", name, ()))
            data.append((len(slots) - 1, tuple(map(at, args)), lit.naf))
            continue
        if data:
            ops.append(("test", tuple(data)))
            data = []
        positions = tuple(i for i, a in enumerate(args) if a in bound)
        free = [a for a in args if a not in bound]
        if positions:
            slots.append(("index", name, positions))
            loop(free, ("index", len(slots) - 1, tuple(at(args[i]) for i in positions)))
        else:
            slots.append(("rel", name, ()))
            loop(free, ("rel", len(slots) - 1, name == head.name))
    if data:
        ops.append(("test", tuple(data)))
    ops.append(("emit", tuple(map(at, head.args)), not set(head.args).issuperset(variables)))
    return ops, slots, len(variables)


def key_getter(numbers: tuple[int, ...]) -> Callable[[list | tuple], object]:
    """The dict key of the values of `numbers` in an environment (as `key_expr`)."""
    if not numbers:
        return lambda env: ()
    return itemgetter(*numbers)  # one number: the value itself; several: a tuple


def _interpreted(ops: list[_Op], steps_slots: list[tuple[str, str, tuple[int, ...]]],
                 head: str, n: int) -> ClauseFn:
    step: Callable[[list, list], None] = _emit_step(*ops[-1][1:])
    for op in reversed(ops[:-1]):
        step = _loop_step(op, step) if op[0] == "loop" else _test_step(op, step)
    slots = tuple(steps_slots)

    def plan(R: dict, I: Callable, D: object, ci: int) -> list:
        S = [D, R[head], [], ci]
        S += [R.get(p, EMPTY) if kind == "rel" else I(p, pos) for kind, p, pos in slots]
        step([None] * n, S)
        return S[2]

    return plan


EMPTY: dict = {}


def _emit_step(head: tuple[int, ...], keep: bool) -> Callable[[list, list], None]:
    key = key_getter(head)

    def emit(env: list, S: list) -> None:
        k = key(env)
        H = S[1]
        if k not in H:
            H[k] = (S[3], tuple(env)) if keep else S[3]
            S[2].append(k)

    return emit


def _test_step(op: _Op, inner: Callable[[list, list], None]) -> Callable[[list, list], None]:
    conds = tuple((4 + slot, key_getter(nums), naf) for slot, nums, naf in op[1])

    def test(env: list, S: list) -> None:
        for slot, key, naf in conds:
            if (key(env) in S[slot]) is naf:
                return
        inner(env, S)

    return test


def _loop_step(op: _Op, inner: Callable[[list, list], None]) -> Callable[[list, list], None]:
    _, src, numbers, checks = op
    kind = src[0]
    slot = 4 + src[1] if kind != "D" else 0
    key = key_getter(src[2]) if kind == "index" else None
    copy = kind == "rel" and src[2]
    single = len(numbers) == 1 and not checks
    binds = tuple((k, v) for k, v in enumerate(numbers) if v >= 0)

    def loop(env: list, S: list) -> None:
        items = S[slot]
        if key is not None:
            items = items.get(key(env), ())
        elif copy:
            items = list(items)
        if single:
            v = numbers[0]
            for x in items:
                env[v] = x
                inner(env, S)
            return
        for x in items:
            if len(numbers) == 1:
                x = (x,)
            for k, v in binds:
                env[v] = x[k]
            if all(x[k] == env[v] for k, v in checks):
                inner(env, S)

    return loop
