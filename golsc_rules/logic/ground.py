"""The finite-domain encoding: the lowered program grounded over k entities, with completion.

Two modes share one grounder:

- symbolic (bounded checks): k entity slots, each with an `act` flag (the active ones are a
  prefix, so a model is a scene of at most k entities) and a sort variable; every scene fact is
  a Boolean variable, constrained as a valid scene requires (well-sorted, not with its negation,
  the observable exclusions);
- scene (entailment): the entities and facts of one scene, closed-world for reported-true and
  reported-false observables.

Derived atoms are defined by Clark's completion: an atom holds iff some ground clause for it
fires. The program is stratified, so for a program without positive recursion (a tight program)
the completion's only model over a scene is the perfect model, the closure's answer
(docs/semantics.md); atoms of a recursive component also carry an integer level that each
supporting clause must decrease, which keeps only well-founded support.
"""

from __future__ import annotations

import itertools
from collections import defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import z3

from golsc_rules.ir.program import Clause, Kind, Lit, Program
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import NeverLit, Pattern, Vocabulary
from golsc_rules.logic.solver import new_solver
from golsc_rules.logic.theory import empty_sorts

Key = tuple[str, tuple[int, ...]]  # a ground atom: program predicate name, entity indices


@dataclass(frozen=True)
class Instance:
    """One ground clause: the clause and the entity index of each of its variables."""

    clause: Clause
    binding: tuple[tuple[str, int], ...]

    def env(self) -> dict[str, int]:
        return dict(self.binding)

    def key(self, lit: Lit) -> Key:
        env = self.env()
        return lit.name, tuple(env[a] for a in lit.args)


class Grounding:
    """Ground terms, the completion and a solver, for k symbolic entities or for one scene."""

    def __init__(self, vocab: Vocabulary, program: Program, k: int | None = None,
                 scene: Scene | None = None, timeout: float = 10.0) -> None:
        if (k is None) == (scene is None):
            raise ValueError("give a bound k or a scene")
        self.vocab = vocab
        self.program = program
        self.scene = scene
        self.solver = new_solver(timeout)
        self.sorts = [s for s in vocab.sorts if s not in empty_sorts(vocab)]
        self.desc = {s: [i for i, t in enumerate(self.sorts) if vocab.is_subsort(t, s)]
                     for s in vocab.sorts}
        self.aux_names = {a.name for a in program.auxiliaries}
        self.defeat_names = {a.name for a in program.auxiliaries if a.defeater is not None}
        self.edb: dict[Key, z3.BoolRef] = {}
        self.idb: dict[Key, z3.BoolRef] = {}
        self.support: dict[Key, list[z3.BoolRef]] = defaultdict(list)
        self.instances: dict[Key, list[Instance]] = defaultdict(list)
        self.fires: dict[tuple[str, Key], list[z3.BoolRef]] = defaultdict(list)
        # as `fires`, without the priorities' defeats: where the rule would fire without them
        self.applicable: dict[tuple[str, Key], list[z3.BoolRef]] = defaultdict(list)
        self.premises: dict[str, list[z3.BoolRef]] = defaultdict(list)
        if scene is not None:
            self.names = [n for n, _ in scene.entities]
            self._scene_sorts = [s for _, s in scene.entities]
            index = {n: i for i, n in enumerate(self.names)}
            self.facts = {(("~" if f.negated else "") + f.atom.pred,
                           tuple(index[a] for a in f.atom.args)) for f in scene.facts}
            self.k = len(self.names)
        else:
            assert k is not None
            self.k = k
            self.names = [f"e{i}" for i in range(k)]
            self.act = [z3.Bool(f"act_{i}") for i in range(k)]
            # one-hot sorts: an active entity has exactly one, an inactive one none
            self.kind = [[z3.Bool(f"sort_{i}_{s}") for s in self.sorts] for i in range(k)]
            self._has: dict[tuple[int, str], z3.BoolRef] = {}
            for i in range(k):
                self.solver.add(z3.Implies(self.act[i], z3.PbEq([(b, 1) for b in self.kind[i]],
                                                                1)))
                self.solver.add(z3.Implies(z3.Not(self.act[i]), z3.Not(z3.Or(self.kind[i]))))
                if i + 1 < k:  # the active entities are a prefix (symmetry breaking)
                    self.solver.add(z3.Implies(self.act[i + 1], self.act[i]))

    @property
    def symbolic(self) -> bool:
        return self.scene is None

    # ---- scene atoms --------------------------------------------------------------------------
    def sort_is(self, e: int, index: int) -> z3.BoolRef:
        """Entity e has sorts[index] as its own sort (a literal, usable as an assumption)."""
        return self.kind[e][index]

    def has_sort(self, e: int, sort: str) -> z3.BoolRef | bool:
        if not self.symbolic:
            return self.vocab.is_subsort(self._scene_sorts[e], sort)
        expr = self._has.get((e, sort))
        if expr is None:
            lits = [self.kind[e][i] for i in self.desc[sort]]
            expr = self._has[(e, sort)] = any_of(lits)
        return expr

    def scene_atom(self, name: str, args: tuple[int, ...]) -> z3.BoolRef | bool:
        base = name.lstrip("~")
        pred = self.vocab.predicates.get(base)
        if pred is not None and pred.sort_of is not None:
            return False if name.startswith("~") else self.has_sort(args[0], pred.sort_of)
        if not self.symbolic:
            return (name, args) in self.facts
        var = self.edb.get((name, args))
        if var is None:
            self._new_fact(base, args)
            var = self.edb[(name, args)]
        return var

    def _new_fact(self, base: str, args: tuple[int, ...]) -> None:
        pos = self.edb[(base, args)] = z3.Bool(self.atom_text(base, args))
        neg = self.edb[("~" + base, args)] = z3.Bool(self.atom_text("~" + base, args))
        pred = self.vocab.predicates.get(base)
        if pred is None:
            return
        ok = all_of([self.has_sort(a, s) for a, s in zip(args, pred.sorts)])  # type: ignore[misc]
        self.solver.add(z3.Implies(pos, ok), z3.Implies(neg, ok), z3.Or(z3.Not(pos), z3.Not(neg)))

    def derived(self, pred: str, args: tuple[int, ...]) -> z3.BoolRef:
        var = self.idb.get((pred, args))
        if var is None:
            var = self.idb[(pred, args)] = z3.Bool(self.atom_text(pred, args))
        return var

    def lit(self, lit: Lit, env: dict[str, int]) -> z3.BoolRef | bool:
        args = tuple(env[a] for a in lit.args)
        if lit.kind is Kind.DERIVED:
            atom = self.derived(lit.pred, args)
            return z3.Not(atom) if lit.naf else atom
        return self.scene_atom(lit.name, args)

    def atom_text(self, name: str, args: Sequence[int]) -> str:
        return f"{name}({', '.join(self.names[a] for a in args)})"

    # ---- grounding ----------------------------------------------------------------------------
    def build(self) -> Grounding:
        """Ground every clause, then add the completion and the observable exclusions."""
        for c in self.program.clauses:
            for inst in self._instances(c):
                self._ground(inst)
        self._complete()
        if self.symbolic:
            self._exclusions()
        return self

    def _instances(self, c: Clause) -> Iterator[Instance]:
        variables = c.variables
        if self.symbolic:
            for values in itertools.product(range(self.k), repeat=len(variables)):
                yield Instance(c, tuple(zip(variables, values)))
            return
        for env in self._join(list(_join_order(c)), {}):
            yield Instance(c, tuple((v, env[v]) for v in variables))

    def _join(self, lits: list[Lit], env: dict[str, int]) -> Iterator[dict[str, int]]:
        """Bindings of a clause over a scene: scene literals bind from the facts, the others
        range over every entity; a scene literal known false prunes the binding."""
        if not lits:
            yield env
            return
        lit, rest = lits[0], lits[1:]
        free = [a for a in dict.fromkeys(lit.args) if a not in env]
        if lit.kind is not Kind.DERIVED and free:
            for args in self._tuples(lit):
                new = _unify(lit.args, args, env)
                if new is not None:
                    yield from self._join(rest, new)
            return
        if lit.kind is not Kind.DERIVED and self.scene_atom(lit.name, tuple(
                env[a] for a in lit.args)) is False:
            return
        for values in itertools.product(range(self.k), repeat=len(free)):
            yield from self._join(rest, {**env, **dict(zip(free, values))})

    def _tuples(self, lit: Lit) -> list[tuple[int, ...]]:
        pred = self.vocab.predicates.get(lit.pred)
        if pred is not None and pred.sort_of is not None:
            if lit.kind is Kind.REPORTED_FALSE:
                return []
            return [(e,) for e in range(self.k) if self.has_sort(e, pred.sort_of)]
        return [args for name, args in self.facts if name == lit.name]

    def _ground(self, inst: Instance) -> None:
        env = inst.env()
        parts: list[z3.BoolRef] = []
        premise: list[z3.BoolRef] = []
        undefeated: list[z3.BoolRef] = []  # parts that are not a priority's defeat
        for x in inst.clause.body:
            value = self.lit(x, env)
            if value is False:
                return
            if value is not True:
                parts.append(value)  # type: ignore[arg-type]
                if not x.naf:
                    premise.append(value)  # type: ignore[arg-type]
                if x.pred not in self.defeat_names:
                    undefeated.append(value)  # type: ignore[arg-type]
        head = inst.clause.head
        key = (head.pred, tuple(env[a] for a in head.args))
        self.derived(*key)
        body = all_of(parts)
        self.support[key].append(body)
        self.instances[key].append(inst)
        if head.pred not in self.aux_names:
            self.fires[(inst.clause.rule_id, key)].append(body)
            self.premises[inst.clause.rule_id].append(all_of(premise))
            if self.defeat_names:
                self.applicable[(inst.clause.rule_id, key)].append(all_of(undefeated))

    def _complete(self) -> None:
        recursive = _recursive(self.program)
        level: dict[Key, z3.ArithRef] = {}
        for key in self.idb:
            if key[0] in recursive:
                level[key] = z3.Int("lvl_" + self.atom_text(*key))
        for key, var in self.idb.items():
            cases = self.support.get(key, [])
            if key not in level:
                self.solver.add(var == any_of(cases))
                continue
            # a recursive atom holds when a clause fires (whatever the levels) and only with a
            # well-founded support; `var == any_of(leveled)` would let bad levels make it false
            leveled = [z3.And(case, *self._decreasing(inst, key, level, recursive))
                       for case, inst in zip(cases, self.instances[key])]
            self.solver.add(z3.Implies(any_of(cases), var), z3.Implies(var, any_of(leveled)))

    def _decreasing(self, inst: Instance, key: Key, level: dict[Key, z3.ArithRef],
                    recursive: dict[str, int]) -> list[z3.BoolRef]:
        out = []
        for x in inst.clause.body:
            k2 = inst.key(x)
            if x.kind is Kind.DERIVED and not x.naf and recursive.get(x.pred) == \
                    recursive[key[0]] and k2 in level:
                out.append(level[k2] < level[key])
        return out

    def _exclusions(self) -> None:
        """Observable exclusions, for the instances whose atoms the grounding uses."""
        for ex in self.vocab.exclusions:
            if ex.left.modality is not None or ex.right.modality is not None:
                continue
            names = list(dict.fromkeys(ex.left.args + ex.right.args))
            for values in itertools.product(range(self.k), repeat=len(names)):
                env = dict(zip(names, values))
                a, b = self._pattern(ex.left, env), self._pattern(ex.right, env)
                if a is not None and b is not None:
                    self.solver.add(z3.Not(z3.And(a, b)))
        for c in self.vocab.constraints:
            for values in itertools.product(range(self.k), repeat=len(c.variables)):
                env = dict(zip(c.variables, values))
                lits = [self._never_lit(x, env) for x in c.lits]
                if all(v is not None and v is not False for v in lits):
                    self.solver.add(z3.Not(all_of([v for v in lits if v is not True])))

    def _never_lit(self, x: NeverLit, env: dict[str, int]) -> z3.BoolRef | bool | None:
        """A constraint literal's scene atom, None when the grounding does not use it."""
        if x.negated:
            return self.edb.get((x.name, tuple(env[a] for a in x.pattern.args)))
        return self._pattern(x.pattern, env)

    def _pattern(self, p: Pattern, env: dict[str, int]) -> z3.BoolRef | None:
        args = tuple(env[a] for a in p.args)
        pred = self.vocab.predicates.get(p.pred)
        if pred is not None and pred.sort_of is not None:
            return self.has_sort(args[0], pred.sort_of)  # type: ignore[return-value]
        return self.edb.get((p.pred, args))

    # ---- queries --------------------------------------------------------------------------
    def fire(self, rule_id: str, pred: str, args: tuple[int, ...]) -> z3.BoolRef:
        """The rule derives the atom (some clause of it fires for these arguments)."""
        return any_of(self.fires.get((rule_id, (pred, args)), []))

    def at_most(self, m: int) -> z3.BoolRef | None:
        """An assumption that keeps the scene to at most m entities (None when m >= k)."""
        return z3.Not(self.act[m]) if m < self.k else None

    def scene_of(self, model: z3.ModelRef) -> tuple[list[tuple[int, str]], list[Key]]:
        """The active entities with their sorts, and the scene facts true in a model."""
        ents = []
        for i in range(self.k):
            if z3.is_true(model.eval(self.act[i], model_completion=True)):
                own = next(j for j, b in enumerate(self.kind[i])
                           if z3.is_true(model.eval(b, model_completion=True)))
                ents.append((i, self.sorts[own]))
        facts = [key for key, var in self.edb.items()
                 if z3.is_true(model.eval(var, model_completion=True))]
        return ents, sorted(facts)


def all_of(args: Sequence[z3.BoolRef]) -> z3.BoolRef:
    """And, built through the C API (z3.And's argument coercion dominates grounding time)."""
    return _nary(z3.Z3_mk_and, args, True)


def any_of(args: Sequence[z3.BoolRef]) -> z3.BoolRef:
    return _nary(z3.Z3_mk_or, args, False)


def _nary(make: object, args: Sequence[z3.BoolRef], empty: bool) -> z3.BoolRef:
    if not args:
        return z3.BoolVal(empty)
    if len(args) == 1:
        return args[0]
    ctx = args[0].ctx
    arr = (z3.Ast * len(args))(*(a.as_ast() for a in args))
    return z3.BoolRef(make(ctx.ref(), len(args), arr), ctx)  # type: ignore[operator]


def _join_order(c: Clause) -> list[Lit]:
    """Scene literals first (they bind variables from facts), then derived and `not` ones."""
    scene = [x for x in c.body if x.kind is not Kind.DERIVED]
    return scene + [x for x in c.body if x.kind is Kind.DERIVED]


def _unify(params: tuple[str, ...], args: tuple[int, ...], env: dict[str, int]
           ) -> dict[str, int] | None:
    new = dict(env)
    for p, a in zip(params, args):
        if new.setdefault(p, a) != a:
            return None
    return new


def _recursive(program: Program) -> dict[str, int]:
    """Predicates of recursive components (a cycle of positive dependencies) -> component."""
    self_loops = {c.head.pred for c in program.clauses
                  if any(x.pred == c.head.pred and not x.naf for x in c.body)}
    out: dict[str, int] = {}
    for i, comp in enumerate(program.components):
        if len(comp) > 1 or comp[0] in self_loops:
            out.update((p, i) for p in comp)
    return out
