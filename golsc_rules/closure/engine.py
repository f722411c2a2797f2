"""The closure engine: compiled semi-naive forward chaining over the lowered program.

`compile_program(corpus_or_rules)` lowers the rules once (`golsc_rules.ir.program`) and keeps a
cache of join plans (`closure.plan`: interpreted from their steps while they have run on few
atoms, then compiled to Python code); `Engine.closure(scene)` computes Cn(scene + rules),
the perfect model of the stratified program, component by component in a topological order of
the dependency graph: a non-recursive component takes one pass over its clauses, a recursive one
iterates semi-naively (each round joins only from the atoms the previous round added). Negation
as failure reads exception auxiliaries of lower, completed components; since nothing else reads
them, they are answered on demand for the keys tested, and computed in full only when read
(hidden atoms, their derivations, `Engine.extend`). Every derived atom keeps
the first derivation found: its clause and the values of the clause variables (the clause alone
when the head holds them all), from which
`Closure.derivation` rebuilds the rule id, the ground premises and the exceptions checked absent.
Output is sorted; derivations depend only on the program and on the order of the scene's facts.
Measured against clingo in bench/bench_closure.py (docs/benchmarks.md).
"""

from __future__ import annotations

import gc
import weakref
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from golsc_rules.closure.plan import (
    EMPTY,
    ClauseFn,
    Plan,
    compile_plan,
    compiled_if_made,
    interpret_plan,
    key_getter,
)
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import (
    Auxiliary,
    Clause,
    Kind,
    Lit,
    Program,
    defeat_text,
    is_auxiliary,
    lower,
)
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import Vocabulary

GIVEN = "given"  # the rule id of a derived atom that was given as a fact
Key = object  # a value (arity 1), a tuple of values, or () (arity 0)
Relations = dict[str, dict]


@dataclass(frozen=True)
class Derivation:
    """How a derived atom follows: the rule, the ground premises, the exceptions found absent."""

    atom: Lit
    rule_id: str
    premises: tuple[Lit, ...]
    absent: tuple[Lit, ...]


@dataclass(frozen=True)
class Defeat:
    """A conclusion a lower rule would draw but a priority defeats: the lower rule's atom and
    premises, the higher rule and its conclusion that excludes the atom. The atom may still
    hold, by another rule."""

    atom: Lit
    rule_id: str
    premises: tuple[Lit, ...]
    by: str
    conclusion: Lit

    def __str__(self) -> str:
        return (f"{self.atom} by {self.rule_id}: defeated by {self.by}, which concludes "
                f"{self.conclusion} (priority {self.by} > {self.rule_id})")


def to_key(args: tuple[str, ...]) -> Key:
    return args[0] if len(args) == 1 else tuple(args)


def from_key(key: Key, arity: int) -> tuple[str, ...]:
    return (key,) if arity == 1 else key  # type: ignore[return-value]


def _fact_key(lit: GroundLiteral | Lit) -> tuple[str, Key]:
    if isinstance(lit, Lit):
        return lit.name, to_key(lit.args)
    name = ("~" if lit.negated else "") + lit.atom.pred
    return name, to_key(lit.atom.args)


@contextmanager
def _collector_paused() -> Iterator[None]:
    """Pause Python's cyclic garbage collector while the closure allocates its atoms.

    A closure makes tens of thousands of small acyclic objects (keys, derivations, `Lit`s);
    with the collector on, they trigger collections that also walk everything else the
    process holds. Reference counting frees them all the same; the young ones are collected
    once when the collector resumes.
    """
    if not gc.isenabled():
        yield
        return
    gc.disable()
    try:
        yield
    finally:
        gc.enable()


@dataclass(frozen=True)
class _Component:
    """Derived predicates evaluated together, and the clauses that define them."""

    preds: tuple[str, ...]
    exit_clauses: tuple[int, ...]  # bodies without predicates of the component
    rec_clauses: tuple[tuple[int, tuple[int, ...]], ...]  # clause, positions of component preds


class _State:
    """Relations and lazily built hash indexes; copy-on-write for `Engine.extend`."""

    __slots__ = ("R", "__weakref__", "arity", "by_pred", "indexes", "owned")

    def __init__(self, relations: Relations, arity: dict[str, int]) -> None:
        self.R = relations
        self.arity = arity
        self.indexes: dict[tuple[str, tuple[int, ...]], dict] = {}
        self.by_pred: dict[str, list[tuple[tuple[int, ...], dict]]] = {}  # indexes of a pred
        self.owned: set[str] | None = None  # None: everything is ours

    def index(self, pred: str, positions: tuple[int, ...]) -> dict:
        found = self.indexes.get((pred, positions))
        if found is None:
            found = self.indexes[(pred, positions)] = {}
            _fill(found, self.R.get(pred, {}), self.arity.get(pred, 0), positions)
            self.by_pred.setdefault(pred, []).append((positions, found))
        return found

    def own(self, pred: str) -> None:
        """Before writing `pred` in a copy: copy its relation, drop its (shared) indexes."""
        if self.owned is None or pred in self.owned:
            return
        self.owned.add(pred)
        self.R[pred] = dict(self.R.get(pred, {}))
        for key in [k for k in self.indexes if k[0] == pred]:
            del self.indexes[key]
        self.by_pred.pop(pred, None)

    def added(self, pred: str, keys: list) -> None:
        """Keep the indexes of `pred` up to date with new atoms (no duplicates in `keys`)."""
        arity = self.arity.get(pred, 0)
        for positions, index in self.by_pred.get(pred, ()):
            _fill(index, keys, arity, positions)

    def copy(self) -> _State:
        out = _State(dict(self.R), self.arity)
        out.indexes = dict(self.indexes)
        out.by_pred = {p: list(v) for p, v in self.by_pred.items()}
        out.owned = set()
        return out


def _bindings(state: _State, body: tuple[Lit, ...], env: dict[str, str]
              ) -> Iterator[dict[str, str]]:
    """Every binding that makes the body hold in a complete state (a plain nested-loop join,
    positive literals first: for explanations, not for the closure itself)."""
    order = sorted(body, key=lambda b: b.naf)
    if not order:
        yield env
        return
    first, rest = order[0], tuple(order[1:])
    rel = state.R.get(first.name, {})
    if first.naf or all(a in env for a in first.args):
        holds = to_key(tuple(env[a] for a in first.args)) in rel
        if holds != first.naf:
            yield from _bindings(state, rest, env)
        return
    arity = len(first.args)
    for key in list(rel):
        new = dict(env)
        if all(new.setdefault(a, v) == v for a, v in zip(first.args, from_key(key, arity))):
            yield from _bindings(state, rest, new)


def _fill(index: dict, keys: Iterable, arity: int, positions: tuple[int, ...]) -> None:
    if arity == 2 and positions == (0,):
        for a, b in keys:
            index.setdefault(a, []).append(b)
    elif arity == 2 and positions == (1,):
        for a, b in keys:
            index.setdefault(b, []).append(a)
    else:
        free = [i for i in range(arity) if i not in positions]
        for key in keys:
            args = from_key(key, arity)
            bound = to_key(tuple(args[i] for i in positions))
            index.setdefault(bound, []).append(to_key(tuple(args[i] for i in free)))


class _OnDemand(dict):
    """An exception auxiliary not computed yet: ``key in it`` asks whether its body holds for
    the key (memoised). `Engine._complete` replaces it with the computed relation."""

    __slots__ = ("check",)

    def __init__(self, check: Callable[[Key], bool]) -> None:
        super().__init__()
        self.check = check

    def __contains__(self, key: object) -> bool:
        return self.check(key)


INTERPRET = 32  # driver atoms a plan is interpreted for before it is compiled
_FOUND, _BOUND = "\x00found", "\x00bound"  # predicates of the existence plans


class Closure:
    """Cn(facts + rules): every derived ground atom with one derivation. Read-only.

    `facts` are the scene's literals the closure was computed from (for `Engine.extend`).
    """

    def __init__(self, engine: Engine, facts: tuple[GroundLiteral | Lit, ...], state: _State,
                 recomputed: bool = False, pending: bool = False) -> None:
        self.engine = engine
        self.facts = facts
        self._state = state
        self.recomputed = recomputed  # set by `Engine.extend` when it fell back
        self._pending = pending  # exception auxiliaries still on demand
        self._atoms: dict[bool, tuple[Lit, ...]] = {}

    def _complete(self) -> _State:
        """The state with every exception auxiliary computed (for hidden atoms, derivations)."""
        if self._pending:
            with _collector_paused():
                self.engine._complete(self._state)
            self._pending = False
        return self._state

    def atoms(self, hidden: bool = False) -> tuple[Lit, ...]:
        """The derived atoms, sorted (exception auxiliaries only with `hidden`)."""
        found = self._atoms.get(hidden)
        if found is None:
            if hidden:
                self._complete()
            with _collector_paused():
                found = self._atoms[hidden] = self._sorted_atoms(hidden)
        return found

    def _sorted_atoms(self, hidden: bool) -> tuple[Lit, ...]:
        R, arity, derived = self._state.R, self._state.arity, Kind.DERIVED
        out: list[Lit] = []
        for pred in self.engine._sorted_preds[hidden]:
            rel = R[pred]
            if not rel:
                continue
            if arity[pred] == 1:  # sorting the values sorts the 1-tuples the same way
                out += [Lit(pred, (k,), derived) for k in sorted(rel)]
            else:
                out += [Lit(pred, k, derived) for k in sorted(rel)]
        return tuple(out)

    def __len__(self) -> int:
        R = self._state.R
        return sum(len(R[p]) for p in self.engine._sorted_preds[False])

    def __contains__(self, atom: object) -> bool:
        lit = self.engine.parse_atom(atom) if isinstance(atom, str) else atom
        if not isinstance(lit, Lit):
            return False
        return to_key(lit.args) in self._state.R.get(lit.name, ())

    def derivation(self, atom: Lit | str) -> Derivation | None:
        """The derivation kept for a derived atom; None if it is not derived."""
        lit = self.engine.parse_atom(atom) if isinstance(atom, str) else atom
        if lit.kind is not Kind.DERIVED or lit.naf:
            return None
        if is_auxiliary(lit.pred):
            self._complete()
        rel = self._state.R.get(lit.pred, {})
        key = to_key(lit.args)
        if key not in rel:
            return None
        found = rel[key]
        if found is None:  # given as a fact (`Engine.closure` of derived atoms): no rule
            return Derivation(Lit(lit.pred, lit.args, Kind.DERIVED), GIVEN, (), ())
        if isinstance(found, int):  # every clause variable is in the head
            clause = self.engine.program.clauses[found]
            env = dict(zip(clause.head.args, lit.args))
        else:
            ci, values = found
            clause = self.engine.program.clauses[ci]
            env = dict(zip(clause.variables, values))
        ground = [Lit(b.pred, tuple(env[a] for a in b.args), b.kind, b.naf) for b in clause.body]
        return Derivation(Lit(lit.pred, lit.args, Kind.DERIVED), clause.rule_id,
                          tuple(g for g in ground if not g.naf), tuple(g for g in ground if g.naf))

    def defeats(self) -> tuple[Defeat, ...]:
        """Every conclusion a priority defeats in this closure: for each lower rule's clause
        whose body holds but for a defeat, one record per higher rule that fires. Sorted."""
        program = self.engine.program
        defeating = {a.name: a for a in program.auxiliaries if a.defeater is not None}
        if not defeating:
            return ()
        state = self._complete()
        out: set[Defeat] = set()
        for clause in program.clauses:
            blockers = [b for b in clause.body if b.naf and b.pred in defeating]
            if not blockers or is_auxiliary(clause.head.pred):
                continue
            rest = tuple(b for b in clause.body if b not in blockers)
            for env in _bindings(state, rest, {}):
                for b in blockers:
                    args = tuple(env[a] for a in b.args)
                    if to_key(args) in state.R.get(b.pred, ()):
                        out.add(self._defeat(clause, env, defeating[b.pred], args))
        return tuple(sorted(out, key=lambda d: (str(d.atom), d.rule_id, d.by,
                                                str(d.conclusion))))

    @staticmethod
    def _defeat(clause: Clause, env: dict[str, str], aux: Auxiliary, args: tuple[str, ...]
                ) -> Defeat:
        ground = Lit(clause.head.pred, tuple(env[a] for a in clause.head.args), Kind.DERIVED)
        premises = tuple(Lit(b.pred, tuple(env[a] for a in b.args), b.kind)
                         for b in clause.body if not b.naf)
        local = dict(zip(aux.args, args))
        c = aux.conclusion
        assert c is not None and aux.defeater is not None
        conclusion = Lit(c.pred, tuple(local.get(a, a) for a in c.args), Kind.DERIVED)
        return Defeat(ground, clause.rule_id, premises, aux.defeater, conclusion)

    def subjects_by_rule(self) -> dict[str, set[str]]:
        """rule id -> the first arguments of the derived atoms whose kept derivation is by
        one of its clauses (`GIVEN` for atoms given as facts): what `derivations` says of
        them, without building the derivations."""
        R, arity, clauses = self._state.R, self._state.arity, self.engine.program.clauses
        out: dict[str, set[str]] = {}
        for pred in self.engine._sorted_preds[False]:
            one = arity[pred] == 1
            for key, found in R[pred].items():
                rule = (GIVEN if found is None else
                        clauses[found if isinstance(found, int) else found[0]].rule_id)
                out.setdefault(rule, set()).add(key if one else key[0])
        return out

    def heads_by_rule(self) -> dict[str, set[tuple[str, ...]]]:
        """rule id -> the arguments of the derived atoms whose kept derivation is by one of its
        clauses (`subjects_by_rule` with every argument, not the first only)."""
        R, arity, clauses = self._state.R, self._state.arity, self.engine.program.clauses
        out: dict[str, set[tuple[str, ...]]] = {}
        for pred in self.engine._sorted_preds[False]:
            n = arity[pred]
            for key, found in R[pred].items():
                rule = (GIVEN if found is None else
                        clauses[found if isinstance(found, int) else found[0]].rule_id)
                out.setdefault(rule, set()).add(from_key(key, n))
        return out

    def derivations(self, hidden: bool = False) -> tuple[Derivation, ...]:
        """One derivation per derived atom, sorted by atom."""
        return tuple(self.derivation(a) for a in self.atoms(hidden))  # type: ignore[misc]


class Engine:
    """A compiled program: lower once, then compute closures of many scenes."""

    def __init__(self, program: Program, vocab: Vocabulary | None = None) -> None:
        self.program = program
        self.vocab = vocab
        self._big = frozenset(vocab.sort_predicate(s) for s in vocab.sorts) if vocab else ()
        self._plans: dict[tuple[int, int], Plan] = {}
        st = _static(program)
        t = st.tables
        self._head, self._positive, self._needs, self._drivers = \
            t.head, t.positive, t.needs, t.drivers
        self._arity, self._inputs, self._naf = t.arity, t.inputs, t.naf
        self._components, self._names, self._derived = st.components, t.names, st.derived
        self._lazy, self._lazy_clauses = st.lazy, st.lazy_clauses
        # exception clauses whose head binds every variable: their check is membership tests
        self._tests: dict[int, Callable[[Relations, Key], bool] | None] = {}
        self._fns: dict[tuple[int, int], ClauseFn] = {}  # compiled plans
        # interpreted plans: the driver atoms they have run on, in which closure (a count)
        self._once: dict[tuple[int, int], tuple[ClauseFn, int, int]] = {}
        self._closures = 0
        self._sorted_preds = st.sorted_preds

    # ---- public ----------------------------------------------------------------------------
    def closure(self, scene: Scene | Iterable[GroundLiteral | Lit]) -> Closure:
        """Cn(scene + rules): the perfect model, with one derivation per derived atom.

        Derived atoms among the facts (deductions received from a roadside unit) are taken as
        given: rules chain from them, and their derivation names the rule `GIVEN`."""
        return self._compute(tuple(scene.facts if isinstance(scene, Scene) else scene))

    def extend(self, closure: Closure, new_facts: Iterable[GroundLiteral | Lit]) -> Closure:
        """The closure of closure.facts + new_facts, computed from the new atoms only.

        Semi-naive: each component joins only from the atoms added so far (new facts, then new
        conclusions). This is exact for the monotone part of the program. When new atoms reach
        an exception (an `_unless_` auxiliary gains an atom), a conclusion derived before may
        no longer hold; then the closure is recomputed from all the facts, and the result says
        so (`Closure.recomputed`). New entities need their sort facts among `new_facts`.
        """
        new_facts = tuple(new_facts)
        keys = [_fact_key(f) for f in new_facts]
        state = closure._complete().copy()
        delta: dict[str, list] = {}
        for name, key in keys:
            if name in self._inputs and key not in state.R.get(name, ()):
                state.own(name)
                if key not in state.R[name]:
                    state.R[name][key] = None
                    delta.setdefault(name, []).append(key)
        for name, new in delta.items():
            state.added(name, new)
        everything = closure.facts + new_facts
        for comp in self._components:
            if self._incremental(state, comp, delta):
                recomputed = self._compute(everything)
                return Closure(self, everything, recomputed._state, recomputed=True,
                               pending=recomputed._pending)
        return Closure(self, everything, state)

    def parse_atom(self, text: str) -> Lit:
        """`MustYield(v1, p1)` -> a ground derived literal."""
        name, _, rest = text.strip().partition("(")
        name = name.strip()
        args = tuple(a.strip() for a in rest.rstrip().rstrip(")").split(",") if a.strip())
        if name.startswith("~"):
            return Lit(name[1:], args, Kind.REPORTED_FALSE)
        return Lit(name, args, Kind.DERIVED if name in self._derived else Kind.OBSERVABLE)

    def exception_text(self, absent: Lit) -> str:
        """What an absent exception auxiliary stands for, on its entities:
        `InsideIntersection(v1) | exists y_1. Directs(y_1, v1)`, or for a priority's,
        `SH-013 concludes MustYield(m1, v1) (priority SH-013 > LN-021)`."""
        aux = self.program.auxiliary(absent.pred)
        if aux is None:
            return str(absent)
        if aux.defeater is not None:
            return defeat_text(aux, absent.args)
        env = dict(zip(aux.args, absent.args))
        parts = []
        for conj in aux.disjuncts:
            inner = " & ".join(str(Lit(b.pred, tuple(env.get(a, a) for a in b.args), b.kind))
                               for b in conj)
            local = list(dict.fromkeys(a for b in conj for a in b.args if a not in env))
            if local and len(conj) > 1:
                inner = f"({inner})"
            parts.append(f"exists {', '.join(local)}. {inner}" if local else inner)
        return " | ".join(parts)

    def plan(self, clause: int, driver: int) -> Plan:
        """The compiled join of a clause driven by one of its body literals (cached)."""
        found = self._plans.get((clause, driver))
        if found is None:
            found = self._plans[(clause, driver)] = compile_plan(
                self.program.clauses[clause], clause, driver, self._big)
        return found

    # ---- evaluation ------------------------------------------------------------------------
    def _compute(self, facts: tuple[GroundLiteral | Lit, ...]) -> Closure:
        self._closures += 1
        with _collector_paused():
            state = self._initial(facts)
            for p in self._lazy:
                state.R[p] = _OnDemand(self._checker(state, p))
            lazy = self._lazy
            for comp in self._components:
                if not lazy.issuperset(comp.preds):
                    self._full(state, comp)
        return Closure(self, facts, state, pending=bool(lazy))

    def _complete(self, state: _State) -> None:
        """Compute the auxiliaries left on demand, with the plans and the order of `_compute`:
        their premises were complete when they would have been computed, and have not changed
        since, so each atom gets the derivation it would have had."""
        for comp in self._components:
            if self._lazy.issuperset(comp.preds):
                for p in comp.preds:
                    state.R[p] = {}
                self._full(state, comp)

    def _checker(self, state: _State, aux: str) -> Callable[[Key], bool]:
        memo: dict[Key, bool] = {}
        clauses = self._lazy_clauses[aux]
        ref = weakref.ref(state)  # the checker lives in the state: no cycle, freed by refcount

        def check(key: Key) -> bool:
            found = memo.get(key)
            if found is None:
                found = memo[key] = any(self._holds(ref(), ci, key)  # type: ignore[arg-type]
                                        for ci in clauses)
            return found

        return check

    def _holds(self, state: _State, ci: int, key: Key) -> bool:
        """Whether the body of clause `ci` holds with its head bound to `key`."""
        test = self._tests.get(ci, _UNSET)
        if test is _UNSET:
            test = self._tests[ci] = _membership(self.program.clauses[ci], self._names[ci])
        if test is not None:
            return test(state.R, key)  # type: ignore[operator]
        fn = self._fns.get((ci, -1)) or self._first_uses(ci, -1, 1)
        state.R[_FOUND] = {}
        return bool(fn(state.R, state.index, (key,), ci))

    def _initial(self, facts: tuple[GroundLiteral | Lit, ...]) -> _State:
        inputs: Relations = {name: {} for name in self._inputs}
        for f in facts:
            if type(f) is GroundLiteral:  # inlined `_fact_key`: the scene's facts are many
                atom = f.atom
                rel = inputs.get("~" + atom.pred if f.negated else atom.pred)
                if rel is not None:
                    args = atom.args
                    rel[args[0] if len(args) == 1 else args] = None
            else:
                name, key = _fact_key(f)
                if name in inputs:
                    inputs[name][key] = None
        for pred in self.program.derived:
            inputs[pred] = {}
        for f in facts:  # derived atoms given as facts (deductions received from elsewhere)
            if type(f) is Lit and f.kind is Kind.DERIVED and f.pred in inputs \
                    and not is_auxiliary(f.pred):
                inputs[f.pred].setdefault(to_key(f.args), None)
        return _State(inputs, self._arity)

    def _fn(self, ci: int, driver: int, size: int) -> ClauseFn:
        found = self._fns.get((ci, driver))
        return found if found is not None else self._first_uses(ci, driver, size)

    def _first_uses(self, ci: int, driver: int, size: int) -> ClauseFn:
        """A plan is interpreted in the first closure that needs it while it has run on at most
        `INTERPRET` driver atoms, and compiled after that, or in any later closure (Python's
        compiler takes ~0.1 ms a plan, as long as interpreting a few dozen atoms, and many plans
        of a program run rarely, or never). Driver -1 is the existence plan of an auxiliary's
        clause, its head bound."""
        key = (ci, driver)
        clause = self.program.clauses[ci] if driver >= 0 else _existence(self.program.clauses[ci])
        d = max(driver, 0)
        made = compiled_if_made(clause, ci, d, self._big)
        if made is not None:  # compiled for this clause before (the same loops): no wait
            self._fns[key] = made.fn
            return made.fn
        fn, work, first = self._once.get(key, (None, 0, self._closures))
        if work + size > INTERPRET or first != self._closures:
            self._once.pop(key, None)
            found = self._fns[key] = compile_plan(clause, ci, d, self._big).fn
            return found
        if fn is None:
            fn = interpret_plan(clause, ci, d, self._big).fn
        self._once[key] = (fn, work + size, first)
        return fn

    def _run(self, state: _State, ci: int, driver: int, source: Iterable) -> list:
        head = self._head[ci]
        if state.owned is not None:
            state.own(head)
        new = self._fn(ci, driver, len(source))(  # type: ignore[arg-type]
            state.R, state.index, source, ci)
        if new and head in state.by_pred:
            state.added(head, new)
        return new

    def _full(self, state: _State, comp: _Component) -> None:
        R, drivers = state.R, self._drivers
        for ci in comp.exit_clauses:
            best, size, source = -1, 0, None
            for i, name in drivers[ci]:  # every positive premise is known; drive the smallest
                rel = R[name]
                if not rel:
                    break
                if best < 0 or len(rel) < size:
                    best, size, source = i, len(rel), rel
            else:
                if source is not None:
                    self._run(state, ci, best, source)
        if comp.rec_clauses:
            delta = {p: list(R[p]) for p in comp.preds if R[p]}
            self._rounds(state, comp, delta)

    def _rounds(self, state: _State, comp: _Component, delta: dict[str, list]
                ) -> dict[str, list]:
        """Semi-naive rounds over the recursive clauses; returns every atom added."""
        added: dict[str, list] = {}
        while delta:
            new_delta: dict[str, list] = {}
            for ci, positions in comp.rec_clauses:
                body = self.program.clauses[ci].body
                if not all(state.R[p] for p in self._needs[ci]):
                    continue
                for j in positions:
                    d = delta.get(body[j].name)
                    if d:
                        new = self._run(state, ci, j, d)
                        if new:
                            new_delta.setdefault(self._head[ci], []).extend(new)
            for p, new in new_delta.items():
                added.setdefault(p, []).extend(new)
            delta = new_delta
        return added

    def _incremental(self, state: _State, comp: _Component, delta: dict[str, list]) -> bool:
        """Propagate `delta` into one component; True when an exception gained an atom."""
        R = state.R
        fresh: dict[str, list] = {}
        for ci in comp.exit_clauses + tuple(ci for ci, _ in comp.rec_clauses):
            body = self.program.clauses[ci].body
            if not all(R[p] for p in self._needs[ci]):
                continue
            for j in self._positive[ci]:
                name = body[j].name
                if name in delta and name not in comp.preds:
                    new = self._run(state, ci, j, delta[name])
                    if new:
                        fresh.setdefault(self.program.clauses[ci].head.name, []).extend(new)
        if comp.rec_clauses and fresh:
            more = self._rounds(state, comp, {p: list(v) for p, v in fresh.items()})
            for p, new in more.items():
                fresh.setdefault(p, []).extend(new)
        for p, new in fresh.items():
            delta.setdefault(p, []).extend(new)
        return any(p in self._naf for p in fresh)


@dataclass(frozen=True)
class _Tables:
    """What the engine reads of each clause, by clause index, found in one pass."""

    head: list[str]  # the head's predicate name
    names: list[tuple[str, ...]]  # the body literals' predicate names (`Lit.name`)
    positive: list[tuple[int, ...]]  # positions of the positive body literals
    needs: list[tuple[str, ...]]  # their predicates, each once
    drivers: list[tuple[tuple[int, str], ...]]  # (position, predicate) of each
    arity: dict[str, int]
    inputs: frozenset[str]  # scene predicates read
    naf: frozenset[str]  # predicates tested with `not`
    driving: frozenset[str]  # predicates of positive body literals


@dataclass(frozen=True)
class _Static:
    """What an engine reads of its program, whatever the scenes: made once per program and
    kept on it (frozen; `ir.program` gives the same object when it lowers the same rules
    again), so a new engine for those rules finds it made. Read only."""

    tables: _Tables
    components: tuple[_Component, ...]
    derived: frozenset[str]
    lazy: frozenset[str]  # exception auxiliaries only ever tested with `not`: on demand
    lazy_clauses: dict[str, list[int]]
    sorted_preds: dict[bool, tuple[str, ...]]


def _static(program: Program) -> _Static:
    found = program.__dict__.get(_STATIC)
    if found is not None:
        return found
    t = _scan(program.clauses)
    lazy = frozenset(p for p in program.derived if is_auxiliary(p) and p not in t.driving)
    lazy_clauses: dict[str, list[int]] = {p: [] for p in lazy}
    for i, h in enumerate(t.head):
        if h in lazy:
            lazy_clauses[h].append(i)
    sorted_preds = {hidden: tuple(sorted(p for p in program.derived
                                         if hidden or not is_auxiliary(p)))
                    for hidden in (False, True)}
    found = _Static(t, _components(program, t.head, t.names), frozenset(program.derived), lazy,
                    lazy_clauses, sorted_preds)
    program.__dict__[_STATIC] = found  # not a field: equality, hashing and repr ignore it
    return found


_STATIC = "_closure_static"
_MEMO = "_closure_scan"  # the key of `_clause_scan`'s memo in a clause's __dict__


def _clause_scan(c: Clause) -> tuple:
    """What `_scan` reads of one clause: head name, body names, positive positions, drivers,
    needs, (name, arity) in order, input names, `not` names. Kept on the clause (frozen, and
    shared by the programs that lower the same rules, `ir.program`'s cache): a new engine for
    those rules finds it made."""
    found = c.__dict__.get(_MEMO)
    if found is not None:
        return found
    reported_false, derived = Kind.REPORTED_FALSE, Kind.DERIVED
    h, body = c.head, c.body
    hn = "~" + h.pred if h.kind is reported_false else h.pred
    ns = tuple(["~" + b.pred if b.kind is reported_false else b.pred for b in body])
    pos = tuple([i for i, b in enumerate(body) if not b.naf])
    drive = tuple([(i, ns[i]) for i in pos])
    pairs = ((hn, len(h.args)), *((n, len(b.args)) for b, n in zip(body, ns)))
    found = (hn, ns, pos, drive, tuple(dict.fromkeys([n for _, n in drive])), pairs,
             tuple(n for b, n in zip(body, ns) if b.kind is not derived),
             tuple(n for b, n in zip(body, ns) if b.naf))
    c.__dict__[_MEMO] = found  # not a field: equality, hashing and repr ignore it
    return found


def _scan(clauses: tuple[Clause, ...]) -> _Tables:
    head, names, positive, needs, drivers = [], [], [], [], []
    arity: dict[str, int] = {}
    inputs: set[str] = set()
    naf: set[str] = set()
    for c in clauses:
        hn, ns, pos, drive, need, pairs, ins, nafs = c.__dict__.get(_MEMO) or _clause_scan(c)
        head.append(hn)
        names.append(ns)
        positive.append(pos)
        drivers.append(drive)
        needs.append(need)
        for n, k in pairs:
            if n not in arity:
                arity[n] = k
        inputs.update(ins)
        naf.update(nafs)
    driving = frozenset(n for ns in needs for n in ns)
    return _Tables(head, names, positive, needs, drivers, arity, frozenset(inputs),
                   frozenset(naf), driving)


def _components(program: Program, head: list[str], names: list[tuple[str, ...]]
                ) -> tuple[_Component, ...]:
    comp_of = {p: k for k, preds in enumerate(program.components) for p in preds}
    exits: list[list[int]] = [[] for _ in program.components]
    recs: list[list[tuple[int, tuple[int, ...]]]] = [[] for _ in program.components]
    for ci, (h, c, ns) in enumerate(zip(head, program.clauses, names)):  # in clause order
        k = comp_of.get(h)
        if k is None:
            continue
        inside = tuple(j for j, b in enumerate(c.body) if not b.naf and comp_of.get(ns[j]) == k)
        if inside:
            recs[k].append((ci, inside))
        else:
            exits[k].append(ci)
    return tuple(_Component(tuple(preds), tuple(e), tuple(r))
                 for preds, e, r in zip(program.components, exits, recs))


_UNSET = object()


def _membership(clause: Clause, names: tuple[str, ...]
                ) -> Callable[[Relations, Key], bool] | None:
    """When the head binds every variable of the clause (and no variable twice), whether its
    body holds for a head key is a test of each body literal, ground: no join plan needed.
    None otherwise. The answer is the existence plan's (tests/test_closure.py checks it)."""
    head = clause.head.args
    if len(set(head)) != len(head) or not set(clause.variables) <= set(head):
        return None
    where = {a: i for i, a in enumerate(head)}
    tests = tuple((n, key_getter(tuple(where[a] for a in b.args)), b.naf)
                  for b, n in zip(clause.body, names))
    one = len(head) == 1

    def holds(R: Relations, key: Key) -> bool:
        values = (key,) if one else key
        for name, get, naf in tests:
            if (get(values) in R.get(name, EMPTY)) is naf:  # type: ignore[arg-type]
                return False
        return True

    return holds


def _existence(clause: Clause) -> Clause:
    """``found :- bound(head args), body``: run on one bound key, it finds whether the body
    holds for it. Kept on the clause, as its plans are (`closure.plan`)."""
    found = clause.__dict__.get(_EXISTENCE)
    if found is None:
        found = clause.__dict__[_EXISTENCE] = Clause(
            Lit(_FOUND, (), Kind.DERIVED),
            (Lit(_BOUND, clause.head.args, Kind.DERIVED), *clause.body), clause.rule_id)
    return found


_EXISTENCE = "_closure_existence"


def compile_program(source: Corpus | Iterable[Rule] | Program,
                    vocab: Vocabulary | None = None) -> Engine:
    """Lower and prepare a corpus, rules or a program once; closures then reuse its plans."""
    with _collector_paused():  # thousands of acyclic objects (see `_collector_paused`)
        if isinstance(source, Corpus):
            return Engine(lower(source.rules, source.vocabulary, source.priorities.pairs),
                          source.vocabulary)
        if isinstance(source, Program):
            return Engine(source, vocab)
        return Engine(lower(list(source), vocab), vocab)
