"""Seeded generators for differential tests and benchmarks: random valid scenes, and a synthetic
152-rule workload shaped like the corpus (solver-notes.md: ~60 monadic and ~40 dyadic
observables, 1-4 premises, ~10% negated premises, chains 3-5 deep).

Scenes are well-sorted and consistent: no literal with its negation, no violated observable
`exclusive` or `never` constraint, no sort-predicate facts beyond those of the entities' sorts.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from golsc_rules.ir import formula as F
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Clause, Kind, Program, is_auxiliary
from golsc_rules.ir.rules import Citation, Rule, RuleLogic
from golsc_rules.ir.scene import Scene, sort_facts
from golsc_rules.ir.vocabulary import NeverLit, Predicate, Sort, Template, Vocabulary, camel


# ---- scenes -----------------------------------------------------------------------------------
@dataclass
class _SceneBuilder:
    """Facts added one by one, each kept only if the scene stays valid.

    The entities fitting each sort, and the positive facts of each predicate, are kept up to
    date so that a step does not scan every entity or fact (a 2,000-entity scene in seconds).
    """

    vocab: Vocabulary
    entities: dict[str, str]
    facts: dict[tuple[str, tuple[str, ...]], bool] = field(default_factory=dict)
    _fit: dict[tuple[str, ...], list[str]] = field(default_factory=dict)
    _positive: dict[str, list[tuple[str, ...]]] = field(default_factory=dict)
    _named: dict[str, list[tuple[str, ...]]] = field(default_factory=dict)  # `P` / `~P` -> args

    def fits(self, entity: str, sort: str) -> bool:
        return self.vocab.is_subsort(self.entities[entity], sort)

    def fitting(self, sorts: tuple[str, ...]) -> list[str]:
        """The entities of every sort in `sorts`, in entity order (cached)."""
        found = self._fit.get(sorts)
        if found is None:
            found = self._fit[sorts] = [e for e in self.entities
                                        if all(self.fits(e, s) for s in sorts)]
        return found

    def add(self, pred: str, args: tuple[str, ...], negated: bool) -> bool:
        p = self.vocab.predicates.get(pred)
        if p is None or not p.observable or p.sort_of is not None:
            return False
        if not all(self.fits(a, s) for a, s in zip(args, p.sorts)):
            return False
        if (pred, args) in self.facts:
            return self.facts[(pred, args)] == negated
        if not negated and self._excluded(pred, args) or self._breaks(pred, args, negated):
            return False
        self.facts[(pred, args)] = negated
        self._named.setdefault(("~" if negated else "") + pred, []).append(args)
        if not negated:
            self._positive.setdefault(pred, []).append(args)
        return True

    def _excluded(self, pred: str, args: tuple[str, ...]) -> bool:
        for ex in self.vocab.exclusions:
            for mine, other in ((ex.left, ex.right), (ex.right, ex.left)):
                if mine.modality is not None or other.modality is not None or mine.pred != pred:
                    continue
                binding = dict(zip(mine.args, args))
                if len(set(mine.args)) != len(mine.args) and any(
                        binding[v] != a for v, a in zip(mine.args, args)):
                    continue
                for qargs in self._positive.get(other.pred, ()):
                    if _agrees(binding, other.args, qargs):
                        return True
        return False

    def _breaks(self, pred: str, args: tuple[str, ...], negated: bool) -> bool:
        """Would the fact complete an instance of a `never` constraint?"""
        name = ("~" if negated else "") + pred
        for c in self.vocab.constraints:
            for i, lit in enumerate(c.lits):
                if lit.name != name:
                    continue
                env: dict[str, str] = {}
                if _agrees_into(env, lit.pattern.args, args) and \
                        self._holds(c.lits[:i] + c.lits[i + 1:], env):
                    return True
        return False

    def _holds(self, lits: tuple[NeverLit, ...], env: dict[str, str]) -> bool:
        if not lits:
            return True
        lit, rest = lits[0], lits[1:]
        p = self.vocab.predicates.get(lit.pattern.pred)
        if p is not None and p.sort_of is not None:
            var = lit.pattern.args[0]
            return any(self.fits(e, p.sort_of) and self._holds(rest, {**env, var: e})
                       for e in ([env[var]] if var in env else self.entities))
        for values in self._named.get(lit.name, ()):
            new = dict(env)
            if _agrees_into(new, lit.pattern.args, values) and self._holds(rest, new):
                return True
        return False

    def scene(self, path: str = "<generated>") -> Scene:
        lits = sort_facts(self.vocab, self.entities)
        lits += [GroundLiteral(F.Atom(p, a), neg) for (p, a), neg in self.facts.items()]
        return Scene(tuple(self.entities.items()), tuple(dict.fromkeys(lits)), path)


def _agrees_into(env: dict[str, str], variables: tuple[str, ...], values: tuple[str, ...]
                 ) -> bool:
    """Extend env in place so that the variables take the values; False on a clash."""
    return all(env.setdefault(v, a) == a for v, a in zip(variables, values))


def _agrees(binding: dict[str, str], variables: tuple[str, ...], values: tuple[str, ...]) -> bool:
    local = dict(binding)
    for v, a in zip(variables, values):
        if local.setdefault(v, a) != a:
            return False
    return True


def random_scene(vocab: Vocabulary, program: Program, rng: random.Random, n_entities: int,
                 facts_per_entity: float = 2.0, negative: float = 0.25, plant: float = 0.6
                 ) -> Scene:
    """A valid random scene; a share `plant` of the steps plants the body of a random clause
    (with its derived premises and, sometimes, an exception) so that rules fire."""
    sorts = sorted(vocab.sorts)
    b = _SceneBuilder(vocab, {f"e{i}": rng.choice(sorts) for i in range(n_entities)})
    by_head: dict[str, list[Clause]] = {}
    for c in program.clauses:
        by_head.setdefault(c.head.pred, []).append(c)
    rule_clauses = [c for c in program.clauses if not is_auxiliary(c.head.pred)]
    observables = [p for p in vocab.predicates.values() if p.observable and p.sort_of is None]
    for _ in range(max(1, round(facts_per_entity * n_entities))):
        if rule_clauses and rng.random() < plant:
            _plant(b, vocab, by_head, rng.choice(rule_clauses), {}, rng, 2, negative)
        elif observables:
            p = rng.choice(observables)
            args = tuple(_entity(b, s, rng) for s in p.sorts)
            if None not in args:
                b.add(p.name, args, rng.random() < negative)  # type: ignore[arg-type]
    return b.scene()


def _entity(b: _SceneBuilder, sort: str, rng: random.Random) -> str | None:
    fit = b.fitting((sort,))
    return rng.choice(fit) if fit else None


def _place_sorts(vocab: Vocabulary, clause: Clause) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for lit in clause.body:
        pred = vocab.predicates.get(_action(vocab, lit.pred) if lit.kind is Kind.DERIVED
                                    else lit.pred)
        if pred is not None and not lit.naf:
            for a, s in zip(lit.args, pred.sorts):
                out.setdefault(a, []).append(s)
    return out


def _action(vocab: Vocabulary, name: str) -> str:
    split = vocab.split_modal_name(name)
    return split[1] if split else name


def _plant(b: _SceneBuilder, vocab: Vocabulary, by_head: dict[str, list[Clause]], clause: Clause,
           binding: dict[str, str], rng: random.Random, depth: int, negative: float) -> None:
    binding = dict(binding)
    for var, sorts in _place_sorts(vocab, clause).items():
        if var in binding:
            continue
        fit = b.fitting(tuple(sorts))
        if not fit:
            return
        binding[var] = rng.choice(fit)
    for lit in clause.body:
        args = tuple(binding.get(a, "") for a in lit.args)
        if "" in args:
            continue
        if lit.kind is Kind.DERIVED and not lit.naf and depth > 0 and lit.pred in by_head:
            sub = rng.choice(by_head[lit.pred])
            _plant(b, vocab, by_head, sub, dict(zip(sub.head.args, args)), rng, depth - 1,
                   negative)
        elif lit.naf and lit.pred in by_head and rng.random() < 0.3:
            sub = rng.choice(by_head[lit.pred])
            _plant(b, vocab, by_head, sub, dict(zip(sub.head.args, args)), rng, depth, negative)
        elif lit.kind is not Kind.DERIVED and rng.random() > 0.1:
            b.add(lit.pred, args, lit.kind is Kind.REPORTED_FALSE)
        elif lit.kind is Kind.OBSERVABLE and rng.random() < negative:
            b.add(lit.pred, args, True)  # the opposite report: this premise fails


# ---- the synthetic workload ------------------------------------------------------------------
WORKLOAD_SORTS = ("agent", "car", "truck", "walker", "spot")


def workload_vocabulary(n_monadic: int = 60, n_dyadic: int = 40, n_actions: int = 60
                        ) -> Vocabulary:
    """A vocabulary for `workload_rules`: observables P0.., D0.. and actions A0.. over `agent`."""
    sorts = {"agent": Sort("agent", None, "agent", "Agent")}
    for s in WORKLOAD_SORTS[1:]:
        sorts[s] = Sort(s, "agent", s, camel(s))
    preds: dict[str, Predicate] = {}
    for sort in sorts.values():
        preds[sort.predicate] = Predicate(sort.predicate, "observable", (sort.name,),
                                          Template((0, "is", "a", sort.name)), "sort", None,
                                          sort.name)
    for i in range(n_monadic):
        preds[f"P{i}"] = Predicate(f"P{i}", "observable", ("agent",), Template((0, f"p{i}")), "-")
    for i in range(n_dyadic):
        preds[f"D{i}"] = Predicate(f"D{i}", "observable", ("agent", "agent"),
                                   Template((0, f"d{i}", 1)), "-")
    for i in range(n_actions):
        arity = 2 if i % 3 == 0 else 1
        preds[f"A{i}"] = Predicate(f"A{i}", "action", ("agent",) * arity,
                                   Template((0, f"a{i}", 1) if arity == 2 else (0, f"a{i}")), "-")
    return Vocabulary(sorts, preds, frozenset(), ())


def workload_rules(vocab: Vocabulary, seed: int = 0, n_rules: int = 152, depth: int = 5
                   ) -> tuple[Rule, ...]:
    """Rules with 1-4 premises over x, y (and an `exists z`), levels 1..depth, ~10% negated."""
    rng = random.Random(seed)
    actions = sorted((p for p in vocab.predicates.values() if p.kind == "action"),
                     key=lambda p: int(p.name[1:]))
    per_level = [n_rules // depth + (1 if i < n_rules % depth else 0) for i in range(depth)]
    concluded: list[list[F.Modal]] = []
    rules: list[Rule] = []
    for level, count in enumerate(per_level):
        heads_here: list[F.Modal] = []
        for _ in range(count):
            rule, head = _workload_rule(vocab, rng, actions, concluded, len(rules), level)
            rules.append(rule)
            heads_here.append(head)
        concluded.append(heads_here)
    return tuple(rules)


def _workload_rule(vocab: Vocabulary, rng: random.Random, actions: list[Predicate],
                   concluded: list[list[F.Modal]], n: int, level: int
                   ) -> tuple[Rule, F.Modal]:
    action = rng.choice(actions)
    modality = rng.choice(list(F.Modality))
    dyadic_head = action.arity == 2
    head = F.Modal(modality, F.Atom(action.name, ("x", "y") if dyadic_head else ("x",)))
    body: list[F.Formula] = []
    if level > 0:  # chain: one premise concluded one level down
        prev = rng.choice(concluded[level - 1])
        body.append(_rebind(prev, rng, dyadic_head))
    uses_y = dyadic_head or any("y" in a.args for a in F.atoms(body[0])) if body else dyadic_head
    if uses_y and not any(isinstance(f, F.Atom) and f.pred.startswith("D") for f in body):
        body.append(F.Atom(f"D{_zipf(rng, 40)}", ("x", "y") if rng.random() < 0.7 else ("y", "x")))
    for _ in range(rng.randint(1, 4) - len(body) if len(body) < 4 else 0):
        r = rng.random()
        if r < 0.55:
            body.append(F.Atom(f"P{_zipf(rng, 60)}", ("x",)))
        elif r < 0.75 and uses_y:
            body.append(F.Atom(f"P{_zipf(rng, 60)}", ("y",)))
        elif r < 0.85:
            z = F.And((F.Atom(f"D{_zipf(rng, 40)}", ("x", "z")),
                       F.Atom(f"P{_zipf(rng, 60)}", ("z",))))
            body.append(F.Exists("z", z))
        else:
            body.append(F.Atom(f"P{_zipf(rng, 60)}", ("x",)))
    if not body:
        body.append(F.Atom(f"P{_zipf(rng, 60)}", ("x",)))
    unless: F.Formula | None = None
    roll = rng.random()
    if roll < 0.05:
        body.append(F.Not(F.Atom(f"P{_zipf(rng, 60)}", ("x",))))
    elif roll < 0.10:
        unless = F.Atom(f"P{_zipf(rng, 60)}", ("x",))
        if level > 0 and rng.random() < 0.5:
            cand = [m for m in concluded[level - 1] if m.atom.args == ("x",)]
            if cand:
                unless = rng.choice(cand)
    logic = RuleLogic(("x", "y") if uses_y else ("x",),
                      body[0] if len(body) == 1 else F.And(tuple(body)), (head,), unless)
    sorts = (("x", "agent"), ("y", "agent")) if uses_y else (("x", "agent"),)
    rule = Rule(f"GW-{n:03d}", f"generated rule {n}", Citation("Generated > workload"), logic,
                sorts)
    return rule, head


def _rebind(m: F.Modal, rng: random.Random, dyadic_head: bool) -> F.Modal:
    if len(m.atom.args) == 1:
        return F.Modal(m.modality, F.Atom(m.atom.pred, ("x",) if not dyadic_head or
                                          rng.random() < 0.7 else ("y",)))
    return F.Modal(m.modality, F.Atom(m.atom.pred, ("x", "y") if rng.random() < 0.7
                                      else ("y", "x")))


def _zipf(rng: random.Random, n: int, skew: float = 1.1) -> int:
    """A predicate index, low ones more often (a few premises are common, most are rare)."""
    weights = [1.0 / (i + 1) ** skew for i in range(n)]
    return rng.choices(range(n), weights)[0]


def workload_scene(vocab: Vocabulary, rng: random.Random, n_entities: int, dense: bool = False
                   ) -> Scene:
    """~5-6 facts per entity (dense: ~8, over closer neighbourhoods), 10% reported false."""
    entities = {f"e{i}": rng.choice(WORKLOAD_SORTS[1:]) for i in range(n_entities)}
    facts: dict[tuple[str, tuple[str, ...]], bool] = {}
    monadic, dyadic, reach = (5, 4, 3) if dense else (3, 2, 6)
    names = list(entities)
    for i, e in enumerate(names):
        for _ in range(monadic):
            facts.setdefault((f"P{_zipf(rng, 60)}", (e,)), rng.random() < 0.1)
        for _ in range(dyadic if n_entities > 1 else 0):
            other = names[(i + rng.randint(1, min(reach, n_entities - 1))) % n_entities]
            facts.setdefault((f"D{_zipf(rng, 40)}", (e, other)), rng.random() < 0.1)
    lits = sort_facts(vocab, entities)
    lits += [GroundLiteral(F.Atom(p, a), neg) for (p, a), neg in facts.items()]
    return Scene(tuple(entities.items()), tuple(lits), "<workload>")
