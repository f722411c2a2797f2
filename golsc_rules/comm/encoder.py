"""The goal-oriented semantic encoder (`eq:goal-ib`) and the baselines behind one interface.

Uplink (`eq:uplink-selection`): a vehicle's candidates are the observable atoms of its view
(sort facts included). Downlink (`eq:downlink-selection`): the roadside unit's candidates are
the duties of its closure that name the receiving vehicle. Strategies:

- ``semantic``: greedy over single atoms and grounding bundles by gain per bit until k atoms,
  lazily re-scored (a unit's stale gain is recomputed when it reaches the top), ties broken by
  the units' atoms in a fixed order. The gain is the drop of the objective: ``gamma-s`` (the
  paper's: minimise H_s(phi | e_hat), `eq:semantic-entropy-reduction`, unweighted, exactly as
  written) or ``distortion`` (minimise sum_h w_h |c(h | e_hat) - t_h|, t_h the sender's own
  verdict: 1 where its closure proves h, else its own c(h | e)).
  ``shortfall`` [choice] is the one-sided distortion sum_h w_h max(0, t_h - c(h | e_hat)):
  only a receiver believing less than the sender knows costs (deduction, not belief, decides
  what the receiver does, so an inflated belief that deduction will not confirm costs nothing).
  Deduction decides truth: a hypothesis that the closure of the message proves (a complete
  grounding, no exception reported: `unless` is negation as failure) has c = 1.
- ``uniform``: k atoms drawn uniformly (seeded); ``premise``: atoms whose predicate occurs in a
  rule's premises first, in a seeded random order, then the rest; ``full``: everything, no
  budget; ``none``: nothing.
"""

from __future__ import annotations

import heapq
import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from golsc_rules.comm import STRATEGIES
from golsc_rules.comm.message import Code, atom_text, sort_key
from golsc_rules.inductive.hypotheses import RuleModel, subject_entities
from golsc_rules.inductive.model import (
    Evidence,
    Prior,
    RuleScore,
    WmcCache,
    pair_activation,
    rule_activation,
    score_rule,
)
from golsc_rules.inductive.support import DialsNotConverged
from golsc_rules.ir.program import Clause, Kind, Lit, Program, is_auxiliary
from golsc_rules.ir.vocabulary import Vocabulary

OBJECTIVES = ("distortion", "shortfall", "gamma-s")
FAMILIES = ("activation", "generalization")
GRANULARITIES = ("subject", "duty")
PRIORS = ("symmetric", "calibrated")


@dataclass(frozen=True)
class Options:
    """The semantic encoder's options (every choice of probability-model.md, kept)."""

    objective: str = "shortfall"  # the best measured (docs/inductive.md)
    family: str = "activation"
    prior: Prior = field(default_factory=Prior)
    bundles: bool = True
    # [choice] a hypothesis per duty atom ("duty": "rule r fires with x1 = e, x2 = f" for a
    # rule whose duty names both, MustYield(x, y), per subject for the others; the best
    # measured, docs/inductive.md) or per subject ("subject": "rule r fires with x1 = e",
    # probability-model.md 9, the existential over x2)
    granularity: str = "duty"
    # [choice] weight of a duty the sender proves about itself: it holds that duty already
    # (the paper: rules whose premises one view supports are evaluated locally)
    local_weight: float = 1.0


@dataclass(frozen=True)
class Unit:
    """A candidate: one atom, or the evidence atoms grounding one rule's premises."""

    atoms: tuple[Lit, ...]
    rule_id: str | None = None

    @property
    def key(self) -> tuple:
        return tuple(sort_key(a) for a in self.atoms)


@dataclass(frozen=True)
class Step:
    """One greedy choice: the atoms it added, its gain per bit and its bits."""

    atoms: tuple[Lit, ...]
    rule_id: str | None
    gain_per_bit: float
    bits: int


@dataclass(frozen=True)
class Selection:
    """An encoder's message and how it was chosen."""

    atoms: tuple[Lit, ...]
    bits: int
    steps: tuple[Step, ...] = ()
    gamma_s: float | None = None  # H_s(phi) - H_s(phi | message), never clipped
    unscored: tuple[str, ...] = ()  # rules whose dials did not converge (scored 0, not hidden)


# ---- knowledge as evidence ---------------------------------------------------------------------
def evidence_values(atoms: Sequence[Lit], vocab: Vocabulary
                    ) -> dict[tuple[str, tuple[str, ...]], bool]:
    """Reported truth values, with the sort predicates an entity's sort rules out (a pedestrian
    is not a vehicle: the vocabulary's `disjoint` declarations) reported false."""
    values: dict[tuple[str, tuple[str, ...]], bool] = {}
    implied = _ruled_out(vocab)
    for a in atoms:
        if a.kind is Kind.DERIVED:
            continue
        values[(a.pred, a.args)] = a.kind is Kind.OBSERVABLE
        if a.kind is Kind.OBSERVABLE:
            for pred in implied.get(a.pred, ()):
                values.setdefault((pred, a.args), False)
    return values


_RULED_OUT: dict[int, tuple[Vocabulary, dict[str, tuple[str, ...]]]] = {}


def _ruled_out(vocab: Vocabulary) -> dict[str, tuple[str, ...]]:
    """sort predicate -> the sort predicates of the sorts disjoint with it (made once)."""
    found = _RULED_OUT.get(id(vocab))
    if found is None or found[0] is not vocab:
        table = {vocab.sort_predicate(s): tuple(vocab.sort_predicate(o) for o in vocab.sorts
                                                if not vocab.compatible(s, o))
                 for s in vocab.sorts}
        found = _RULED_OUT[id(vocab)] = (vocab, table)
    return found[1]


def entities_of(atoms: Sequence[Lit]) -> tuple[str, ...]:
    return tuple(sorted({x for a in atoms for x in a.args}))


class Scorer:
    """The hypotheses of one sender (rule x subject) and their probabilities on a message.

    The rules in play are those with a premise (other than a sort guard) over a predicate of
    the sender's knowledge: any other rule's hypotheses are moved by sort facts alone.
    """

    def __init__(self, models: Sequence[RuleModel], vocab: Vocabulary, knowledge: Sequence[Lit],
                 proved: Mapping[str, set[tuple[str, ...]]], options: Options,
                 cache: WmcCache | None = None,
                 prove: Callable[[Sequence[Lit]], Mapping[str, set[tuple[str, ...]]]] | None
                 = None, sender: str | None = None) -> None:
        self.prove = prove
        self.vocab, self.options = vocab, options
        self.cache = cache or WmcCache()
        self.entities = entities_of(knowledge)
        sorts_preds = sort_predicates(vocab)
        known = {a.pred for a in knowledge} - sorts_preds
        sorts = _entity_sorts(knowledge, vocab)
        self.models = tuple(m for m in models if (m.body_predicates - sorts_preds) & known)
        self.sort_preds = sorts_preds
        self.unscored: set[str] = set()  # rules whose dials did not converge (reported)
        self._memo: dict[tuple, np.ndarray] = {}
        self.subjects = {m.rule_id: subject_entities(m, sorts, vocab) for m in self.models}
        self.models = tuple(m for m in self.models if self.subjects[m.rule_id])
        self.pairwise = {m.rule_id: options.granularity == "duty" and m.pair_head
                         and options.family == "activation" for m in self.models}
        #: the hypotheses of each rule: (subject,) or (subject, x2), in the order of its beliefs
        self.hypotheses = {m.rule_id: (tuple((s, b) for s in self.subjects[m.rule_id]
                                             for b in self.entities)
                                       if self.pairwise[m.rule_id]
                                       else tuple((s,) for s in self.subjects[m.rule_id]))
                           for m in self.models}
        self.weights = {m.rule_id: (np.full(len(self.hypotheses[m.rule_id]), m.weight)
                                    if options.objective != "gamma-s"
                                    else np.ones(len(self.hypotheses[m.rule_id])))
                        for m in self.models}
        own = self.beliefs(knowledge)
        self.targets = {}
        for m in self.models:
            done = self._proved(m.rule_id, proved.get(m.rule_id, set()))
            self.targets[m.rule_id] = np.array(
                [1.0 if h in done else b for h, b in zip(self.hypotheses[m.rule_id],
                                                         own[m.rule_id])])
        if sender is not None and options.local_weight != 1.0:
            for m in self.models:
                done = self._proved(m.rule_id, proved.get(m.rule_id, set()))
                for i, h in enumerate(self.hypotheses[m.rule_id]):
                    if h[0] == sender and h in done:
                        self.weights[m.rule_id][i] *= options.local_weight
        if options.objective == "shortfall":  # only what the sender believes more than a prior
            empty = self.beliefs([])
            self.models = tuple(m for m in self.models
                                if np.any(self.targets[m.rule_id] > empty[m.rule_id] + 1e-9))
        self.by_pred: dict[str, list[int]] = {}  # predicate -> the rules in play that use it
        for i, m in enumerate(self.models):
            for p in m.predicates:
                self.by_pred.setdefault(p, []).append(i)

    def beliefs(self, atoms: Sequence[Lit], only: Sequence[int] | None = None
                ) -> dict[str, np.ndarray]:
        """c(h | atoms) for the hypotheses of every rule in play (or of `only`)."""
        by_pred: dict[str, list[tuple[tuple[str, tuple[str, ...]], bool]]] = {}
        for item in sorted(evidence_values(atoms, self.vocab).items()):
            by_pred.setdefault(item[0][0], []).append(item)
        chosen = self.models if only is None else [self.models[i] for i in only]
        out = {}
        for m in chosen:  # the rule's evidence: the values of its predicates, in one order
            items = tuple(x for p in m.sorted_predicates for x in by_pred.get(p, ()))
            key = (m.rule_id, items)
            found = self._memo.get(key)
            if found is None:
                found = self._memo[key] = self._score(m, dict(items))
            out[m.rule_id] = found
        if self.prove is not None and atoms:
            for rid, heads in self.prove(atoms).items():
                if rid in out and (self.options.family == "activation"):
                    done = self._proved(rid, heads)
                    hit = [i for i, h in enumerate(self.hypotheses[rid]) if h in done]
                    if hit:
                        out[rid] = out[rid].copy()
                        out[rid][hit] = 1.0
        return out

    def _proved(self, rule_id: str, heads: set[tuple[str, ...]]) -> set[tuple[str, ...]]:
        """The rule's hypotheses that these derived atoms' arguments make true."""
        if self.pairwise.get(rule_id):
            return {h[:2] for h in heads}
        return {h[:1] for h in heads}

    def _score(self, m: RuleModel, values: dict[tuple[str, tuple[str, ...]], bool]
               ) -> np.ndarray:
        """A rule's hypotheses on evidence restricted to its language (memoised by it)."""
        evidence = Evidence(self.entities, values)
        try:
            if self.pairwise[m.rule_id]:
                return pair_activation(m, evidence, self.options.prior,
                                       self.subjects[m.rule_id], self.cache).ravel()
            if self.options.family == "activation":  # the same numbers, first order when cheap
                return rule_activation(m, evidence, self.options.prior, self.subjects[m.rule_id],
                                       self.cache)
            return self._value(score_rule(m, evidence, self.options.prior,
                                          self.subjects[m.rule_id], self.cache))
        except DialsNotConverged:
            self.unscored.add(m.rule_id)
            return np.zeros(len(self.hypotheses[m.rule_id]))

    def _value(self, s: RuleScore) -> np.ndarray:
        if self.options.family == "generalization":
            return np.full(len(s.subjects), s.generalization)
        return s.activation

    def rule_loss(self, rule_id: str, c: np.ndarray) -> float:
        """The rule's part of the objective (lower is better)."""
        w = self.weights[rule_id]
        if self.options.objective == "gamma-s":
            return float(np.sum(w * c * (1.0 - c)))
        if self.options.objective == "shortfall":
            return float(np.sum(w * np.maximum(0.0, self.targets[rule_id] - c)))
        return float(np.sum(w * np.abs(c - self.targets[rule_id])))

    def affected(self, atoms: Sequence[Lit], before: Sequence[Lit] = (),
                 premises_only: bool = False) -> list[int]:
        """The rules in play whose language (or, with `premises_only`, whose premises) hold a
        predicate whose values the atoms change (a sort fact also reports the disjoint sorts
        false)."""
        old = evidence_values(before, self.vocab)
        new = evidence_values(list(before) + list(atoms), self.vocab)
        preds = {k[0] for k, v in new.items() if old.get(k) != v}
        found = {i for p in preds for i in self.by_pred.get(p, ())}
        if premises_only:
            found = {i for i in found if preds & self.models[i].body_predicates}
        return sorted(found)


def _entity_sorts(knowledge: Sequence[Lit], vocab: Vocabulary) -> dict[str, str]:
    """The most specific sort each entity is known to have (from its sort facts)."""
    by_pred = {vocab.sort_predicate(s): s for s in vocab.sorts}
    out: dict[str, str] = {}
    for a in knowledge:
        s = by_pred.get(a.pred)
        if s is not None and a.kind is Kind.OBSERVABLE:
            e = a.args[0]
            if e not in out or vocab.is_subsort(s, out[e]):
                out[e] = s
    return out


# ---- units ------------------------------------------------------------------------------------
def bundles(program: Program, knowledge: Sequence[Lit], sort_preds: frozenset[str]
            ) -> tuple[Unit, ...]:
    """Grounding bundles: for each clause and each grounding of its variables over the
    knowledge's entities, the knowledge atoms matching its premises (at least two atoms, one of
    them not a sort guard; partial bundles included)."""
    have = set(knowledge)
    by_name: dict[str, list[Lit]] = {}
    for a in knowledge:
        by_name.setdefault(a.name, []).append(a)
    ents = entities_of(knowledge)
    found: dict[tuple, Unit] = {}
    for c in program.clauses:
        if is_auxiliary(c.head.pred):
            continue
        for env in _bindings(c, by_name, ents, sort_preds):
            atoms = [g for g in (_ground(lit, env) for lit in c.body
                                 if not lit.naf and lit.kind is not Kind.DERIVED) if g in have]
            atoms = list(dict.fromkeys(atoms))
            if len(atoms) >= 2 and any(a.pred not in sort_preds for a in atoms):
                unit = Unit(tuple(sorted(atoms, key=sort_key)), c.rule_id)
                found.setdefault(unit.key, unit)
    return tuple(found[k] for k in sorted(found))


def _ground(lit: Lit, env: Mapping[str, str]) -> Lit:
    return Lit(lit.pred, tuple(env[a] for a in lit.args), lit.kind)


def _bindings(c: Clause, by_name: Mapping[str, list[Lit]], ents: Sequence[str],
              sort_preds: frozenset[str]) -> list[dict[str, str]]:
    """Bindings of the clause's variables in which some non-sort premise matches an atom."""
    variables = c.variables
    out: dict[tuple[str, ...], dict[str, str]] = {}
    for lit in c.body:
        if lit.naf or lit.kind is Kind.DERIVED or lit.pred in sort_preds:
            continue
        for a in by_name.get(lit.name, ()):
            env = dict(zip(lit.args, a.args))
            if any(env[v] != x for v, x in zip(lit.args, a.args)):  # R(x, x) on R(a, b)
                continue
            free = [v for v in variables if v not in env]
            for fill in _product(free, ents):
                full = {**env, **fill}
                out.setdefault(tuple(full[v] for v in variables), full)
    return [out[k] for k in sorted(out)]


def _product(free: Sequence[str], ents: Sequence[str]) -> list[dict[str, str]]:
    envs: list[dict[str, str]] = [{}]
    for v in free:
        envs = [{**e, v: x} for e in envs for x in ents]
    return envs


def sort_predicates(vocab: Vocabulary) -> frozenset[str]:
    """The vocabulary's sort predicates (sort guards: not premises of note on their own)."""
    return frozenset(vocab.sort_predicate(s) for s in vocab.sorts)


# ---- selection --------------------------------------------------------------------------------
def greedy(scorer: Scorer, candidates: Sequence[Lit], units: Sequence[Unit], k: int,
           code: Code) -> Selection:
    """Greedy by gain per bit until k atoms (or no candidate is left), scored lazily.

    Every objective is a sum of non-negative per-rule losses, so a unit's gain is at most the
    loss left in the rules it touches, per bit of its new atoms: every unit waits in the queue
    under that bound, or under its exact gain from an earlier step, and is scored exactly only
    when it reaches the top. Gains may grow as the message fills (a premise is worth more once
    the rest of its grounding is sent): after each step the units that complement it (bundles
    that share an atom with it, bundles of a rule whose loss it changed) go back under their
    bound, so a completed grounding is never passed over for a stale value; other stale gains
    are taken as they are (lazy greedy).

    A sort fact is not a unit on its own [choice]: it travels in the bundles of the premises it
    guards (alone it moves every rule's hypotheses a little and none decisively)."""
    chosen: list[Lit] = []
    have: set[Lit] = set()
    current = scorer.beliefs([])
    base_h = sum(scorer.rule_loss(r, c) for r, c in current.items())
    loss = {r: scorer.rule_loss(r, c) for r, c in current.items()}
    sort_preds = scorer.sort_preds
    singles = [Unit((a,)) for a in sorted(candidates, key=sort_key) if a.pred not in sort_preds]
    pool = list(dict.fromkeys(singles + list(units)))
    touches = [frozenset(scorer.models[j].rule_id for j in scorer.affected(list(u.atoms)))
               for u in pool]
    version = [0] * len(pool)
    heap = [(-_bound(touches[i], u, have, loss, code), u.key, i, -1, 0)
            for i, u in enumerate(pool)]
    heapq.heapify(heap)
    steps: list[Step] = []
    while heap and len(chosen) < k:
        neg, key, i, at, ver = heapq.heappop(heap)
        unit = pool[i]
        new = [a for a in unit.atoms if a not in have]
        if ver != version[i] or not new or len(new) > k - len(chosen):
            continue
        if at != len(steps):  # a bound, or a gain from before the last step: score it now
            version[i] += 1
            heapq.heappush(heap, (-_gain(scorer, unit, chosen, have, loss, code), key, i,
                                  len(steps), version[i]))
            continue
        chosen += new
        have.update(new)
        updated = scorer.beliefs(chosen, scorer.affected(new, chosen[:-len(new)]))
        changed = set()
        for r, c in updated.items():
            value = scorer.rule_loss(r, c)
            if value != loss[r]:
                changed.add(r)
            loss[r] = value
        steps.append(Step(tuple(new), unit.rule_id, -neg, code.length(new)))
        for j, u in enumerate(pool):  # complements of the step go back under their bound
            if u.rule_id in changed or any(a in have for a in u.atoms):
                version[j] += 1
                heapq.heappush(heap, (-_bound(touches[j], u, have, loss, code), u.key, j, -1,
                                      version[j]))
    final = sum(loss.values())
    gamma = None
    if scorer.options.objective == "gamma-s":
        gamma = base_h - final
    return Selection(tuple(chosen), code.length(chosen), tuple(steps), gamma,
                     tuple(sorted(scorer.unscored)))


def _bound(touches: frozenset[str], unit: Unit, have: set[Lit], loss: Mapping[str, float],
           code: Code) -> float:
    """An upper bound of the unit's gain per bit: the loss left in the rules it touches."""
    new = [a for a in unit.atoms if a not in have]
    if not new:
        return float("-inf")
    return sum(loss[r] for r in touches) / code.length(new)


def _gain(scorer: Scorer, unit: Unit, chosen: list[Lit], have: set[Lit],
          loss: Mapping[str, float], code: Code) -> float:
    new = [a for a in unit.atoms if a not in have]
    if not new:
        return float("-inf")
    # [choice] under shortfall, what a unit does through a rule's exceptions alone can only
    # lower that rule's activations, which shortfall never rewards: such rules are left out of
    # the gain (not out of the losses kept after a step), a third of the rules to re-score
    affected = scorer.affected(new, chosen, scorer.options.objective == "shortfall")
    if not affected:
        return 0.0
    after = scorer.beliefs(chosen + new, affected)
    drop = sum(loss[r] - scorer.rule_loss(r, c) for r, c in after.items())
    return drop / code.length(new)


def random_pick(candidates: Sequence[Lit], k: int, seed: str) -> tuple[Lit, ...]:
    """`uniform`: k of the candidates, drawn uniformly with a seeded generator."""
    ordered = sorted(candidates, key=sort_key)
    rng = random.Random(seed)
    return tuple(rng.sample(ordered, min(k, len(ordered))))


def premise_pick(candidates: Sequence[Lit], k: int, seed: str, premises: set[str]
                 ) -> tuple[Lit, ...]:
    """`premise`: atoms whose predicate occurs in some rule's premises first (seeded order)."""
    ordered = sorted(candidates, key=sort_key)
    rng = random.Random(seed)
    rng.shuffle(ordered)
    first = [a for a in ordered if a.name in premises]
    rest = [a for a in ordered if a.name not in premises]
    return tuple((first + rest)[:k])


def premise_names(program: Program) -> set[str]:
    """The program predicates (``P``, ``~P``, duties) that occur in some rule's premises."""
    return {lit.name for c in program.clauses if not is_auxiliary(c.head.pred)
            for lit in c.body if not lit.naf}


def describe(atoms: Sequence[Lit]) -> list[str]:
    return [atom_text(a) for a in atoms]
