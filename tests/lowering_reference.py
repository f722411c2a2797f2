"""A frozen copy of the straightforward lowering (golsc_rules/ir/program.py at commit c84a9a3).

tests/test_program.py checks that the optimised `lower` gives exactly this program (clauses,
order, auxiliaries, names, spans) on the corpus and on generated workloads.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable

from golsc_rules.errors import Diagnostic, GolscError, error
from golsc_rules.ir import formula as F
from golsc_rules.ir.program import (  # the helpers the optimisation left unchanged
    Auxiliary,
    Clause,
    Kind,
    Lit,
    Program,
    _base,
    _components,
    _cycle,
    _unbound,
    auxiliary_name,
)
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.vocabulary import Vocabulary, camel

# ---- lowering ---------------------------------------------------------------------------------
Conj = tuple[Lit, ...]


class _Lowering:
    """One rule's lowering: fresh names for `exists` variables and NNF/DNF of its formulas."""

    def __init__(self, rule: Rule, vocab: Vocabulary | None) -> None:
        self.rule = rule
        self.vocab = vocab
        self.used: set[str] = set(rule.logic.variables)

    def fresh(self, name: str) -> str:
        if name not in self.used:
            self.used.add(name)
            return name
        for k in itertools.count(1):
            candidate = f"{name}_{k}"
            if candidate not in self.used:
                self.used.add(candidate)
                return candidate
        raise AssertionError("unreachable")

    def dnf(self, f: F.Formula, positive: bool = True,
            env: dict[str, str] | None = None) -> list[Conj]:
        """The disjuncts of f (or of ~f), each a conjunction of literals."""
        env = env or {}
        if isinstance(f, F.Atom):
            return [(self._atom(f, positive, env),)]
        if isinstance(f, F.Modal):
            if not positive:
                raise self._bad_negation(f, "a conclusion cannot be negated")
            args = tuple(env.get(a, a) for a in f.atom.args)
            return [(Lit(f.name, args, Kind.DERIVED, span=f.span),)]
        if isinstance(f, F.Not):
            return self.dnf(f.arg, not positive, env)
        if isinstance(f, F.Exists):
            if not positive:
                raise self._bad_negation(f, "a negated `exists` has no reading as a rule")
            return self.dnf(f.body, True, {**env, f.var: self.fresh(f.var)})
        if isinstance(f, (F.And, F.Or)):
            parts = [self.dnf(a, positive, env) for a in f.args]
            return _product(parts) if isinstance(f, F.And) == positive else _union(parts)
        if isinstance(f, F.Implies):  # A -> B is ~A | B
            left, right = self.dnf(f.left, not positive, env), self.dnf(f.right, positive, env)
            return _union([left, right]) if positive else _product([left, right])
        return self._iff(f, positive, env)

    def _iff(self, f: F.Iff, positive: bool, env: dict[str, str]) -> list[Conj]:
        # A <-> B is (A & B) | (~A & ~B); its negation (A & ~B) | (~A & B)
        a, na = self.dnf(f.left, True, env), self.dnf(f.left, False, env)
        b, nb = self.dnf(f.right, True, env), self.dnf(f.right, False, env)
        if positive:
            return _union([_product([a, b]), _product([na, nb])])
        return _union([_product([a, nb]), _product([na, b])])

    def _atom(self, f: F.Atom, positive: bool, env: dict[str, str]) -> Lit:
        args = tuple(env.get(a, a) for a in f.args)
        if positive:
            return Lit(f.pred, args, Kind.OBSERVABLE, span=f.span)
        pred = self.vocab.predicates.get(f.pred) if self.vocab is not None else None
        if pred is not None and not pred.observable:
            raise self._bad_negation(f, f"'{f.pred}' is an action: only observables can be "
                                     "reported false")
        return Lit(f.pred, args, Kind.REPORTED_FALSE, span=f.span)

    def _bad_negation(self, f: F.Formula, why: str) -> GolscError:
        return GolscError(error(
            "V208", f"rule {self.rule.id}: {why} (negation, also through `->` or `<->`, "
            "may only apply to observable atoms)", f.span or self.rule.span,
            "state the condition as an exception with `unless`, or negate observable atoms"))


def _product(parts: list[list[Conj]]) -> list[Conj]:
    out: list[Conj] = [()]
    for disjuncts in parts:
        out = [tuple(dict.fromkeys(c + d)) for c in out for d in disjuncts]
    return out


def _union(parts: list[list[Conj]]) -> list[Conj]:
    return list(dict.fromkeys(c for disjuncts in parts for c in disjuncts))


def lower(rules: Iterable[Rule], vocab: Vocabulary | None = None) -> Program:
    """Lower checked IR rules to a stratified normal program (see the module docstring)."""
    clauses: list[Clause] = []
    auxiliaries: list[Auxiliary] = []
    diags: list[Diagnostic] = []
    taken: set[str] = set()
    for rule in rules:
        try:
            rc, ra = _lower_rule(rule, vocab, taken)
        except GolscError as exc:
            diags.extend(exc.diagnostics)
            continue
        clauses.extend(rc)
        auxiliaries.extend(ra)
    if diags:
        raise GolscError(diags)
    strata, components = stratify(clauses)
    return Program(tuple(clauses), strata, components, tuple(auxiliaries))


def _lower_rule(rule: Rule, vocab: Vocabulary | None, taken: set[str]
                ) -> tuple[list[Clause], list[Auxiliary]]:
    low = _Lowering(rule, vocab)
    body = low.dnf(rule.logic.body)
    aux_clauses, auxes = _exceptions(rule, low, taken)
    naf = tuple(Lit(a.name, a.args, Kind.DERIVED, True, rule.logic.unless.span
                    if rule.logic.unless is not None else None) for a in auxes)
    out: list[Clause] = []
    for conj in body:
        for head in rule.logic.heads:
            h = Lit(head.name, head.atom.args, Kind.DERIVED, span=head.span)
            guards = _guards(rule, vocab, conj, (h, *naf))
            out.append(Clause(h, conj + guards + naf, rule.id, rule.span))
    return out + aux_clauses, auxes


def _exceptions(rule: Rule, low: _Lowering, taken: set[str]
                ) -> tuple[list[Clause], list[Auxiliary]]:
    if rule.logic.unless is None:
        return [], []
    universal = rule.logic.variables
    groups: dict[tuple[str, ...], list[Conj]] = {}
    for conj in low.dnf(rule.logic.unless):
        mentioned = {v for lit in conj for v in lit.args}
        groups.setdefault(tuple(v for v in universal if v in mentioned), []).append(conj)
    clauses, auxes = [], []
    n = 0
    for args, disjuncts in groups.items():
        n += 1
        while auxiliary_name(rule.id, n) in taken:
            n += 1
        name = auxiliary_name(rule.id, n)
        taken.add(name)
        auxes.append(Auxiliary(name, rule.id, args, tuple(disjuncts)))
        head = Lit(name, args, Kind.DERIVED, span=rule.logic.unless.span)
        clauses.extend(Clause(head, conj, rule.id, rule.span) for conj in disjuncts)
    return clauses, auxes


def _guards(rule: Rule, vocab: Vocabulary | None, conj: Conj, needs: tuple[Lit, ...]
            ) -> tuple[Lit, ...]:
    """Sort-predicate literals for the rule variables the positive literals do not sort."""
    sorts = dict(rule.sorts)
    bound = {v for lit in conj for v in lit.args}
    wanted = [v for v in rule.logic.variables
              if v in bound or any(v in lit.args for lit in needs)]
    out: list[Lit] = []
    for v in wanted:
        if v in bound and (vocab is None or v not in sorts or _sorted_by(vocab, conj, v, sorts[v])):
            continue
        if v not in sorts:
            raise GolscError(_unbound(rule, v))
        pred = vocab.sort_predicate(sorts[v]) if vocab is not None else camel(sorts[v])
        out.append(Lit(pred, (v,), Kind.OBSERVABLE))
    return tuple(out)


def _sorted_by(vocab: Vocabulary, conj: Conj, var: str, sort: str) -> bool:
    for lit in conj:
        pred = vocab.predicates.get(_base(lit))
        if pred is None:
            continue
        if any(a == var and vocab.is_subsort(s, sort) for a, s in zip(lit.args, pred.sorts)):
            return True
    return False


# ---- stratification ---------------------------------------------------------------------------
def stratify(clauses: Iterable[Clause]
             ) -> tuple[tuple[tuple[str, ...], ...], tuple[tuple[str, ...], ...]]:
    """(strata, components) of the derived predicates; GolscError on a cycle through `not`."""
    clauses = list(clauses)
    nodes: dict[str, None] = {}
    edges: dict[tuple[str, str], Clause | None] = {}
    for c in clauses:
        nodes.setdefault(c.head.pred)
        for lit in c.body:
            if lit.kind is Kind.DERIVED:
                nodes.setdefault(lit.pred)
                key = (lit.pred, c.head.pred)
                if lit.naf or key not in edges:
                    edges[key] = c if lit.naf else edges.get(key)
    comps = _components(list(nodes), [e for e in edges])
    comp_of = {p: i for i, comp in enumerate(comps) for p in comp}
    level = [0] * len(comps)
    incoming: dict[int, list[tuple[int, bool]]] = {}
    for (a, b), neg in edges.items():
        if comp_of[a] == comp_of[b] and neg is not None:
            raise GolscError(_cycle(neg, a, b))
        incoming.setdefault(comp_of[b], []).append((comp_of[a], neg is not None))
    for i in range(len(comps)):  # components are in topological order
        level[i] = max((level[j] + int(neg) for j, neg in incoming.get(i, []) if j != i),
                       default=0)
    strata = [sorted(p for i, comp in enumerate(comps) if level[i] == k for p in comp)
              for k in range(max(level, default=-1) + 1)]
    return tuple(tuple(s) for s in strata), tuple(tuple(c) for c in comps)
