"""The uninterpreted-sort encoding: the lowered program read classically over an unbounded domain.

Entities are an uninterpreted Z3 sort; each has one vocabulary sort (`sort_of`, an enumeration),
and a sort predicate holds for that sort and its ancestors. An observable P and its reported-false
twin ~P are two predicates (perception is open-world); a derived predicate (a modal atom, or an
exception auxiliary) is a predicate too. A clause `head :- body` is the formula
forall vars. body -> head; `not _unless_R_n(..)` is the negation of the auxiliary's definition
(the disjunction of the exception's cases), so `unless E` reads as `~E`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import z3

from golsc_rules.ir.program import Auxiliary, Clause, Lit, Program
from golsc_rules.ir.vocabulary import Pattern, Vocabulary
from golsc_rules.logic.theory import Constraint, conclusion_exclusions, empty_sorts

_ENCODINGS = [0]


class FolEncoding:
    """Z3 terms for one vocabulary and program over an uninterpreted sort of entities."""

    def __init__(self, vocab: Vocabulary, program: Program) -> None:
        self.vocab = vocab
        self.program = program
        self.entity = z3.DeclareSort("Entity")
        names = list(vocab.sorts)
        _ENCODINGS[0] += 1  # Z3 keeps sort names per context: one enumeration per encoding
        self.kind_sort, consts = z3.EnumSort(f"Kind{_ENCODINGS[0]}", names)
        self.kind = dict(zip(names, consts))
        self.sort_of = z3.Function("sort_of", self.entity, self.kind_sort)
        self.desc = {s: [t for t in names if vocab.is_subsort(t, s)] for s in names}
        self.aux: dict[str, Auxiliary] = {a.name: a for a in program.auxiliaries}
        self._funcs: dict[str, z3.FuncDecl] = {}
        self._fresh = 0

    # ---- terms ------------------------------------------------------------------------------
    def var(self, name: str) -> z3.ExprRef:
        self._fresh += 1
        return z3.Const(f"{name}!{self._fresh}", self.entity)

    def const(self, name: str) -> z3.ExprRef:
        return z3.Const(name, self.entity)

    def func(self, name: str, arity: int) -> z3.FuncDecl:
        f = self._funcs.get(name)
        if f is None:
            f = z3.Function(name, *([self.entity] * arity), z3.BoolSort())
            self._funcs[name] = f
        return f

    def has_sort(self, term: z3.ExprRef, sort: str) -> z3.BoolRef:
        return z3.Or([self.sort_of(term) == self.kind[s] for s in self.desc[sort]])

    def atom(self, name: str, args: Sequence[z3.ExprRef]) -> z3.BoolRef:
        """A scene or derived predicate by program name (`P`, `~P`, `MustYield`, `_unless_..`)."""
        base = name.lstrip("~")
        pred = self.vocab.predicates.get(base)
        if pred is not None and pred.sort_of is not None:
            # a sort fact follows from the entity's sort; its negation is never a valid report
            return z3.BoolVal(False) if name.startswith("~") else self.has_sort(args[0],
                                                                                 pred.sort_of)
        return self.func(name, len(args))(*args)

    def lit(self, lit: Lit, env: dict[str, z3.ExprRef]) -> z3.BoolRef:
        args = [env[a] for a in lit.args]
        if lit.naf:
            return z3.Not(self.aux_holds(lit.pred, args))
        return self.atom(lit.name, args)

    def conj(self, lits: Iterable[Lit], env: dict[str, z3.ExprRef]) -> z3.BoolRef:
        return z3.And([self.lit(x, env) for x in lits])

    def exists(self, names: Sequence[str], env: dict[str, z3.ExprRef],
               build: object) -> z3.BoolRef:
        """exists names. build(env') with fresh bound variables for the names."""
        bound = {n: self.var(n) for n in names}
        body = build({**env, **bound})  # type: ignore[operator]
        return z3.Exists(list(bound.values()), body) if bound else body

    def aux_holds(self, name: str, args: Sequence[z3.ExprRef]) -> z3.BoolRef:
        """The exception auxiliary, by its definition: some case of the exception holds."""
        aux = self.aux[name]
        env = dict(zip(aux.args, args))
        cases = []
        for disjunct in aux.disjuncts:
            local = [v for v in dict.fromkeys(a for x in disjunct for a in x.args) if v not in env]
            cases.append(self.exists(local, env, lambda e, d=disjunct: self.conj(d, e)))
        return z3.Or(cases)

    # ---- clauses and rules ------------------------------------------------------------------
    def clause(self, c: Clause) -> z3.BoolRef:
        """forall vars. body -> head."""
        env = {v: self.var(v) for v in c.variables}
        body = self.conj(c.body, env)
        head = self.lit(c.head, env)
        return z3.ForAll(list(env.values()), z3.Implies(body, head)) if env else \
            z3.Implies(body, head)

    def rule_clauses(self, rule_id: str) -> list[Clause]:
        """The clauses of a rule that conclude (auxiliaries are inlined by definition)."""
        return [c for c in self.program.clauses
                if c.rule_id == rule_id and c.head.pred not in self.aux]

    def rule(self, rule_id: str) -> z3.BoolRef:
        return z3.And([self.clause(c) for c in self.rule_clauses(rule_id)])

    def violated(self, rule_id: str, consts: dict[str, z3.ExprRef]) -> z3.BoolRef:
        """Some clause of the rule fires at the skolem constants while its head is false."""
        cases = []
        for c in self.rule_clauses(rule_id):
            env = {v: consts[v] if v in consts else self.var(v) for v in c.variables}
            cases.append(z3.And(self.conj(c.body, env), z3.Not(self.lit(c.head, env))))
        return z3.Or(cases)

    def firing(self, clauses: Sequence[Clause], head_args: Sequence[z3.ExprRef],
               premises_only: bool = False) -> z3.BoolRef:
        """Some clause fires for the given head arguments (local variables existential)."""
        cases = []
        for c in clauses:
            env: dict[str, z3.ExprRef] = {}
            eqs = []
            for v, t in zip(c.head.args, head_args):
                if v in env:
                    eqs.append(env[v] == t)
                else:
                    env[v] = t
            local = [v for v in c.variables if v not in env]
            body = [x for x in c.body if not (premises_only and x.naf)]
            cases.append(self.exists(local, env, lambda e, b=body, q=eqs:
                                     z3.And(*q, self.conj(b, e))))
        return z3.Or(cases)

    # ---- axioms -----------------------------------------------------------------------------
    def axioms(self) -> list[z3.BoolRef]:
        """What every valid scene satisfies: well-sorted facts, no fact with its negation,
        the observable exclusions and constraints, and no entity of a sort declared disjoint
        from an ancestor."""
        out: list[z3.BoolRef] = []
        for p in self.vocab.predicates.values():
            if not p.observable or p.sort_of is not None:
                continue
            xs = [self.var(f"a{i}") for i in range(p.arity)]
            sorted_ = z3.And([self.has_sort(x, s) for x, s in zip(xs, p.sorts)])
            pos, neg = self.atom(p.name, xs), self.atom("~" + p.name, xs)
            out.append(z3.ForAll(xs, z3.And(z3.Implies(pos, sorted_), z3.Implies(neg, sorted_),
                                            z3.Not(z3.And(pos, neg)))))
        for ex in self.vocab.exclusions:
            if ex.left.modality is None and ex.right.modality is None:
                out.append(self.exclusion(ex.left, ex.right))
        for c in self.vocab.constraints:
            env = {v: self.var(v) for v in c.variables}
            both = z3.And([self.atom(x.name, [env[a] for a in x.pattern.args]) for x in c.lits])
            out.append(z3.ForAll(list(env.values()), z3.Not(both)))
        x = self.var("e")
        for s in empty_sorts(self.vocab):
            out.append(z3.ForAll([x], z3.Not(self.sort_of(x) == self.kind[s])))
        return out

    def exclusion(self, left: Pattern, right: Pattern) -> z3.BoolRef:
        env = {v: self.var(v) for v in dict.fromkeys(left.args + right.args)}
        both = z3.And(self.pattern(left, env), self.pattern(right, env))
        return z3.ForAll(list(env.values()), z3.Not(both))

    def pattern(self, p: Pattern, env: dict[str, z3.ExprRef]) -> z3.BoolRef:
        name = p.pred if p.modality is None else p.modality.prefix + p.pred
        return self.atom(name, [env[a] for a in p.args])

    def constraints(self, used: set[str] | None = None) -> list[tuple[Constraint, z3.BoolRef]]:
        """The conclusion exclusions (declared and built in) as formulas."""
        return [(c, self.exclusion(c.left, c.right))
                for c in conclusion_exclusions(self.vocab, used)]

    def sort_witnesses(self) -> list[z3.BoolRef]:
        """Every sort that can have entities has one (the many-sorted reading: no empty sort)."""
        empty = empty_sorts(self.vocab)
        return [self.sort_of(self.const(f"some_{s}")) == self.kind[s]
                for s in self.vocab.sorts if s not in empty]
