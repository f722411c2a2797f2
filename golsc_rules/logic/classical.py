"""The classical reading of the rules over a fixed domain of one entity of each inhabited sort:
every observable and derived atom is a free Boolean, a clause is `body -> head`, `unless E`
reads `~E`; one assumption literal per rule and per conclusion constraint, for unsat cores."""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from typing import TypeAlias

import z3

from golsc_rules.ir.program import Auxiliary, Clause, Kind, Lit, Program
from golsc_rules.ir.vocabulary import NeverLit, Vocabulary
from golsc_rules.logic.ground import Key, all_of, any_of
from golsc_rules.logic.solver import new_solver
from golsc_rules.logic.theory import (
    Constraint,
    conclusion_exclusions,
    derived_heads,
    empty_sorts,
    pattern_name,
)

Value: TypeAlias = z3.BoolRef | bool


class Classical:
    """Rules as implications over the witnesses of the sorts; `rule_lit` / `constraint_lit`."""

    def __init__(self, vocab: Vocabulary, program: Program, timeout: float,
                 rlimit: int = 0) -> None:
        self.vocab = vocab
        self.program = program
        self.sorts = [s for s in vocab.sorts if s not in empty_sorts(vocab)]
        self.k = len(self.sorts)
        self.solver = new_solver(timeout, rlimit=rlimit)
        self.atoms: dict[Key, z3.BoolRef] = {}
        self.aux: dict[str, Auxiliary] = {a.name: a for a in program.auxiliaries}
        self._aux_cache: dict[Key, Value] = {}
        self.rule_lit: dict[str, z3.BoolRef] = {}
        self.constraint_lit: dict[str, tuple[Constraint, z3.BoolRef]] = {}
        self._sub: dict[tuple[str, str], bool] = {}

    def subsort(self, sub: str, sup: str) -> bool:
        key = (sub, sup)
        if key not in self._sub:
            self._sub[key] = self.vocab.is_subsort(sub, sup)
        return self._sub[key]

    def build(self) -> Classical:
        for c in self.program.clauses:
            if c.head.pred in self.aux:
                continue
            lit = self.rule_lit.setdefault(c.rule_id, z3.Bool(f"rule:{c.rule_id}"))
            for env in self._bindings(c.variables, c.body):
                body = self._conj(c.body, env)
                if body is not False:
                    head = self.atom(c.head.name, tuple(env[a] for a in c.head.args))
                    parts = [_negate(lit), head] if body is True else \
                        [_negate(lit), _negate(body), head]
                    self.solver.add(any_of(parts))
        self._scene_axioms()
        for i, con in enumerate(conclusion_exclusions(self.vocab, derived_heads(self.program))):
            lit = z3.Bool(f"constraint:{i}")
            self.constraint_lit[str(lit)] = (con, lit)
            for left, right in self._pattern_pairs(con):
                if left != right and left in self.atoms and right in self.atoms:
                    self.solver.add(z3.Implies(lit, z3.Not(z3.And(self.atoms[left],
                                                                  self.atoms[right]))))
        return self

    # ---- atoms ----------------------------------------------------------------------------
    def fits(self, pred: str, args: tuple[int, ...]) -> bool:
        p = self.vocab.predicates.get(pred)
        return p is None or all(self.subsort(self.sorts[a], s)
                                for a, s in zip(args, p.sorts))

    def atom(self, name: str, args: tuple[int, ...]) -> z3.BoolRef:
        key = (name, args)
        if key not in self.atoms:
            text = f"{name}({', '.join(self.sorts[a] for a in args)})"
            self.atoms[key] = z3.Bool(text)
        return self.atoms[key]

    def lit(self, x: Lit, env: dict[str, int]) -> Value:
        args = tuple(env[a] for a in x.args)
        if x.naf:
            return _not(self.aux_holds(x.pred, args))
        if x.kind is Kind.DERIVED:
            return self.atom(x.pred, args)
        p = self.vocab.predicates.get(x.pred)
        if p is not None and p.sort_of is not None:
            return x.kind is Kind.OBSERVABLE and self.subsort(self.sorts[args[0]],
                                                                       p.sort_of)
        if not self.fits(x.pred, args):
            return False
        return self.atom(x.name, args)

    def _conj(self, lits: tuple[Lit, ...], env: dict[str, int]) -> Value:
        parts: list[Value] = []
        for x in lits:
            v = self.lit(x, env)
            if v is False:
                return False
            if v is not True:
                parts.append(v)
        return all_of(parts) if parts else True

    def aux_holds(self, name: str, args: tuple[int, ...]) -> Value:
        key = (name, args)
        if key not in self._aux_cache:
            aux = self.aux[name]
            base = dict(zip(aux.args, args))
            cases: list[z3.BoolRef] = []
            for d in aux.disjuncts:
                names = [v for v in dict.fromkeys(a for x in d for a in x.args) if v not in base]
                for env in self._bindings(tuple(names), d, base):
                    v = self._conj(d, env)
                    if v is True:
                        self._aux_cache[key] = True
                        return True
                    if v is not False:
                        cases.append(v)
            self._aux_cache[key] = any_of(cases) if cases else False
        return self._aux_cache[key]

    def _bindings(self, names: tuple[str, ...], lits: tuple[Lit, ...],
                  base: dict[str, int] | None = None) -> Iterator[dict[str, int]]:
        """Bindings of names over the domain, keeping only sorts some positive literal allows."""
        allowed = {v: [e for e in range(self.k) if self._allowed(v, e, lits)] for v in names}
        for values in itertools.product(*(allowed[v] for v in names)):
            yield {**(base or {}), **dict(zip(names, values))}

    def _allowed(self, var: str, e: int, lits: tuple[Lit, ...]) -> bool:
        for x in lits:
            if x.naf or x.kind is Kind.DERIVED or var not in x.args:
                continue
            p = self.vocab.predicates.get(x.pred)
            if p is None:
                continue
            sorts = (p.sort_of,) if p.sort_of is not None else p.sorts
            if any(a == var and not self.subsort(self.sorts[e], s)
                   for a, s in zip(x.args, sorts)):
                return False
        return True

    def _scene_axioms(self) -> None:
        """No fact with its negation; the observable exclusions, over the atoms in use."""
        for (name, args), var in list(self.atoms.items()):
            if name.startswith("~") and (name[1:], args) in self.atoms:
                self.solver.add(z3.Not(z3.And(var, self.atoms[(name[1:], args)])))
        for ex in self.vocab.exclusions:
            if ex.left.modality is None and ex.right.modality is None:
                for left, right in self._pattern_pairs(Constraint(ex.left, ex.right)):
                    if left in self.atoms and right in self.atoms:
                        self.solver.add(z3.Not(z3.And(self.atoms[left], self.atoms[right])))
        for c in self.vocab.constraints:
            for values in itertools.product(range(self.k), repeat=len(c.variables)):
                lits = [self._never_lit(x, dict(zip(c.variables, values))) for x in c.lits]
                if all(v is not None and v is not False for v in lits):
                    self.solver.add(_negate(all_of([v for v in lits if v is not True])))

    def _never_lit(self, x: NeverLit, env: dict[str, int]) -> Value | None:
        """A constraint literal over the witnesses, None when no clause uses its atom."""
        args = tuple(env[a] for a in x.pattern.args)
        p = self.vocab.predicates.get(x.pattern.pred)
        if p is not None and p.sort_of is not None:
            return self.subsort(self.sorts[args[0]], p.sort_of)
        return self.atoms.get((x.name, args))

    def _pattern_pairs(self, c: Constraint) -> Iterator[tuple[Key, Key]]:
        names = list(dict.fromkeys(c.left.args + c.right.args))
        for values in itertools.product(range(self.k), repeat=len(names)):
            env = dict(zip(names, values))
            yield (pattern_name(c.left), tuple(env[a] for a in c.left.args)), \
                (pattern_name(c.right), tuple(env[a] for a in c.right.args))




def _negate(v: z3.BoolRef) -> z3.BoolRef:
    return z3.BoolRef(z3.Z3_mk_not(v.ctx.ref(), v.as_ast()), v.ctx)


def _not(v: Value) -> Value:
    if v is True or v is False:
        return not v
    return _negate(v)


def clause_count(program: Program) -> int:
    return sum(1 for c in program.clauses if not c.head.hidden)


__all__ = ["Classical", "Clause"]
