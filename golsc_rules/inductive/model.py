"""The random-support Dirichlet-Categorical model of one rule's local language, on evidence.

`score_rule` takes a `RuleModel`, ground evidence and a `Prior`, and returns the posterior
existence dials (`eq:rsdc-D3`, self-consistent `rem:rsdc-selfconsistency`), the soft counts
(`eq:rsdc-equalsplit`), the marginal probability of the evidence (`eq:rsdc-softmarg`, and
exactly by `eq:rsdc-expectation` for complete observations in a small language), the
probability of each subject's activation (probability-model.md section 7.3) and of the rule as
a generalization (`eq:rsdc-genpost`). Types are handled in leaves of one membership pattern
(`language.partition`), never one by one.

Priors: ``symmetric`` (the paper's: every Q-type has weight 1/K, every slot rate 1/2) and
``calibrated`` (Carnap's lambda-gamma system: type weights gamma_i = product of per-slot base
rates, estimated from recorded rounds by ``golsc-rules calibrate``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import dataclasses
import itertools
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.special import gammaln, logsumexp
from scipy.stats import binom

from golsc_rules.inductive.hypotheses import RuleModel
from golsc_rules.inductive.language import (
    Cube,
    Language,
    MAX_LEAVES,
    Term,
    TooManyLeaves,
    cube_mass,
    cube_of,
    masks,
    partition,
    wmc,
)
from golsc_rules.inductive.support import Dials, posterior_dial_unobserved, q_M, solve_dials

Values = Mapping[tuple[str, tuple[str, ...]], bool]

#: [slots] when every observation cube leaves at least this many slots free (1/|B_t| <= 2^-12),
#: the first-order (mean-field) model is used: it agrees with the grouped one to about 1e-3
MEAN_FIELD_FREE = 12
EXACT_MAX_UNIMPLICATED = 4096  # [types] the exact marginal sums over this many widths at most


@dataclass(frozen=True)
class Prior:
    """Hyperparameters: Carnap's lambda, the Beta(a, b) existence dials, slot base rates."""

    name: str = "symmetric"
    lam: float = 2.0  # total prior pseudo-count [choice]
    a: float = 1.0
    b: float = 1.0
    rates: Mapping[str, float] = field(default_factory=dict)  # predicate -> P(true); calibrated
    source: tuple[str, ...] = ()
    #: [choice] P(true) of a slot that only a rule's `unless` exceptions use, in that rule's
    #: language (None: the slot's rate like any other): an exception is the unusual case
    exception_rate: float | None = None

    @cached_property
    def key(self) -> str:
        """What the slot rates depend on (caches of model counts are keyed by it)."""
        return (f"{self.name}:{hash(tuple(sorted(self.rates.items())))}:"
                f"{self.exception_rate}")

    @property
    def rho0(self) -> float:
        return self.a / (self.a + self.b)

    def slot_rates(self, model: RuleModel) -> np.ndarray:
        """P(slot true) for each slot of the rule's language (1/2 when not calibrated)."""
        rates = [self.rates.get(p, 0.5) for p, _ in model.language.slots]
        if self.exception_rate is not None:
            for i in model.exception_slots:
                rates[i] = self.exception_rate
        return np.array(rates, dtype=float)


#: [choice] P(true) of a slot only `unless` exceptions use, under the ``sceptical`` prior: the
#: handbook states a duty and the unusual cases that lift it, so an unreported exception is
#: taken to be rare (the calibrated base rates of the bundled rounds have median 0.02)
SCEPTICAL_EXCEPTION_RATE = 1.0 / 16.0


def sceptical_prior() -> Prior:
    """The symmetric prior with `SCEPTICAL_EXCEPTION_RATE` for the exceptions' own slots."""
    return Prior("sceptical", exception_rate=SCEPTICAL_EXCEPTION_RATE)


@dataclass(frozen=True)
class Evidence:
    """The entities of the scene (fixing M) and the reported truth values of ground atoms."""

    entities: tuple[str, ...]
    values: Values


@dataclass(frozen=True)
class RuleScore:
    """The model of one rule on one piece of evidence."""

    rule_id: str
    subjects: tuple[str, ...]
    activation: np.ndarray  # per subject
    generalization: float  # c(forall (A -> C) | e), eq:rsdc-genpost
    dials: Dials
    M: int
    leaves: int
    log_c_mean_width: float  # eq:rsdc-softmarg
    log_c_exact: float | None  # eq:rsdc-expectation over the width (None when too many widths)
    pairs: dict[tuple[str, ...], float] = field(default_factory=dict)  # p per observation
    approximate: bool = False  # the mean-field fallback (`_mean_field`) was used


class WmcCache:
    """P(antecedent | leaf) per rule and leaf (restricted to the slots the antecedent uses)."""

    def __init__(self) -> None:
        self._found: dict[tuple[str, str, int, int], tuple[float, float]] = {}
        self._memos: dict[tuple[str, str], dict] = {}
        self._tables: dict[tuple[str, str], _FirstOrder] = {}
        #: (rule, prior, cubes, multiplicities) -> P(antecedent | cube), `_grouped_activation`
        self.grouped: dict[tuple, np.ndarray] = {}

    def first_order(self, model: RuleModel, prior: Prior) -> _FirstOrder:
        """The rule's table of P(antecedent | cube) by bit masks (`rule_activation`)."""
        key = (model.rule_id, prior.key)
        found = self._tables.get(key)
        if found is None:
            found = self._tables[key] = _FirstOrder(self, model, prior)
        return found

    def get(self, model: RuleModel, prior: Prior, leaf: tuple[int, int], rates: np.ndarray
            ) -> tuple[float, float]:
        used = model.used_mask
        fixed = leaf[0] & used
        key = (model.rule_id, prior.key, fixed, leaf[1] & fixed)
        found = self._found.get(key)
        if found is None:
            given = cube_of(fixed, key[3])
            uniform = wmc(model.terms, given, [0.5] * len(rates),
                          self._memos.setdefault((model.rule_id, "symmetric"), {}))
            weighted = uniform if prior.name == "symmetric" else wmc(
                model.terms, given, rates, self._memos.setdefault((model.rule_id, prior.key), {}))
            found = self._found[key] = (uniform, weighted)
        return found


class _FirstOrder(dict):
    """P(antecedent | cube) under a prior for one rule, by the cube's bit masks."""

    def __init__(self, cache: WmcCache, model: RuleModel, prior: Prior) -> None:
        super().__init__()
        self.cache, self.model, self.prior = cache, model, prior
        self.rates = prior.slot_rates(model)

    def add(self, cell: tuple[int, int]) -> float:
        p = self[cell] = self.cache.get(self.model, self.prior, cell, self.rates)[1]
        return p


def score_rule(model: RuleModel, evidence: Evidence, prior: Prior, subjects: Sequence[str],
               cache: WmcCache | None = None, exact: bool = False,
               max_leaves: int = MAX_LEAVES, mean_field_free: int = MEAN_FIELD_FREE
               ) -> RuleScore:
    """The posterior of the rule's hypotheses (one per subject) given the evidence."""
    cache = cache or WmcCache()
    lang = model.language
    entities = tuple(dict.fromkeys((*evidence.entities, *subjects)))
    keys, uniq, mult, which = canonical(*observations(lang, entities, evidence.values))
    M = len(keys)
    if uniq and min(lang.T - len(c) for c in uniq) >= mean_field_free and not exact:
        return _mean_field(model, prior, subjects, keys, uniq, mult, which, cache)
    try:
        g = _grouped(model, prior, uniq, mult, M, cache, max_leaves)
    except TooManyLeaves:
        return _mean_field(model, prior, subjects, keys, uniq, mult, which, cache)
    p_obs = np.clip(g.p_cube[which], 0.0, 1.0)
    activation = _activation(keys, p_obs, subjects)
    return RuleScore(model.rule_id, tuple(subjects), activation,
                     _generalization(g.pa[:, 0], g.dials.rho_post, g.log2_sizes), g.dials, M,
                     g.leaves, _log_c_mean_width(g.soft, g.log2_sizes, g.dials, prior, M),
                     _log_c_exact(g.soft, g.log2_sizes, prior, M) if exact else None,
                     dict(zip(keys, p_obs.tolist())))


def canonical(keys: tuple[tuple[str, ...], ...], uniq: tuple[Cube, ...], mult: np.ndarray,
              which: np.ndarray
              ) -> tuple[tuple[tuple[str, ...], ...], tuple[Cube, ...], np.ndarray, np.ndarray]:
    """The distinct cubes in the order of their masks (the observations unchanged): the model
    depends on the multiset of cubes alone, and computing it in one order makes its numbers a
    function of that multiset, bit for bit (so a memo keyed by it is exact)."""
    order = sorted(range(len(uniq)), key=lambda i: masks(uniq[i]))
    rank = np.empty(len(order), dtype=np.intp)
    rank[order] = np.arange(len(order))
    return keys, tuple(uniq[i] for i in order), mult[order], rank[which]


@dataclass(frozen=True)
class _Grouped:
    """The grouped model on a multiset of cubes: what the hypotheses' numbers are made of."""

    p_cube: np.ndarray  # P(antecedent | the pair's cube), per distinct cube
    pa: np.ndarray  # per leaf: P(antecedent | leaf), uniform and under the prior
    dials: Dials
    soft: np.ndarray  # per leaf: its total soft count
    log2_sizes: np.ndarray
    leaves: int


def _grouped(model: RuleModel, prior: Prior, uniq: Sequence[Cube], mult: np.ndarray, M: int,
             cache: WmcCache, max_leaves: int = MAX_LEAVES) -> _Grouped:
    """Posterior dials (eq:rsdc-D3, self-consistent), soft counts (eq:rsdc-equalsplit) and the
    probability of the antecedent in each distinct cube, by leaves of one membership pattern
    (`language.partition`); raises `TooManyLeaves`."""
    lang = model.language
    part = partition(lang.T, uniq, mult, max_leaves)
    log2_sizes = part.log2_sizes
    fixed = np.array([len(c) for c in uniq], dtype=float)
    # log(1 - 1/|B_c|) for each distinct cube, |B_c| = 2^(T - fixed)
    with np.errstate(divide="ignore"):  # a complete observation: log(1 - 1) = -inf
        log_keep = np.log1p(-np.exp2(fixed - lang.T))
    finite = np.isfinite(log_keep)
    log_miss = part.member[:, finite].astype(float) @ (mult[finite] * log_keep[finite])
    log_miss[part.member[:, ~finite].any(axis=1)] = -np.inf  # inside a complete observation
    dials = solve_dials(np.exp2(log2_sizes), log_miss, prior.rho0, prior.lam, M)
    rho = dials.rho_post
    # the leaf's total soft count: sum over its types of m~_i (eq:rsdc-equalsplit)
    leaf_fixed = lang.T - log2_sizes
    soft = (part.member * np.exp2(fixed[None, :] - leaf_fixed[:, None])) @ mult
    rates = prior.slot_rates(model)
    if prior.name == "symmetric":
        gamma = np.exp2(log2_sizes - lang.T)
    else:
        gamma = np.array([cube_mass(cube_of(*leaf), rates) for leaf in part.leaves])
    omega = dials.w_bar / 2.0 ** lang.T  # mean width as a fraction of K
    pa = np.array([cache.get(model, prior, leaf, rates) for leaf in part.leaves]).reshape(-1, 2)
    prior_w = prior.lam * gamma / omega if omega > 0 else np.zeros_like(gamma)
    W = rho * (soft + prior_w)
    WA = rho * (soft * pa[:, 0] + prior_w * pa[:, 1])
    num = part.member.T.astype(float) @ WA
    den = part.member.T.astype(float) @ W
    p_cube = np.divide(num, den, out=np.zeros_like(num), where=den > 0)
    return _Grouped(p_cube, pa, dials, soft, log2_sizes, len(part.leaves))


def rule_activation(model: RuleModel, evidence: Evidence, prior: Prior,
                    subjects: Sequence[str], cache: WmcCache | None = None) -> np.ndarray:
    """`score_rule(...).activation`, the same numbers, computed for the subjects' observations
    only when the first-order regime holds (every observation cube leaves `MEAN_FIELD_FREE`
    slots free): there a pair's probability of the antecedent is its cube's weighted model count
    and nothing couples the pairs, so neither the other pairs, the dials nor the marginal are
    needed. Otherwise the grouped model is run in full (`score_rule`)."""
    cache = cache or WmcCache()
    lang = model.language
    entities = tuple(dict.fromkeys((*evidence.entities, *subjects)))
    m1, m2, duo = _observation_masks(lang, evidence.values)
    if not _first_order(lang, entities, m1, m2, duo):
        return _grouped_activation(model, evidence, prior, subjects, entities, cache)
    table = cache.first_order(model, prior)
    if lang.pair and lang.T <= MASK_BITS:
        f, v = _pair_cells(subjects, entities, m1, m2, duo)
        p = np.clip(_lookup(table, f, v), 0.0, 1.0)
        with np.errstate(divide="ignore"):  # p = 1: log(0) = -inf
            terms = np.log1p(-p)
        own = [entities.index(x) for x in subjects]
        terms[np.arange(len(subjects)), own] = 0.0  # no pair (s, s)
        # summed in the order of the pairs (cumsum is sequential), as `_activation` does
        total = np.cumsum(terms, axis=1)[:, -1] if len(entities) else np.zeros(len(subjects))
        return 0.0 - np.expm1(total)
    keys, cells = _cells(lang, subjects, entities, m1, m2, duo)
    probs = [table[c] if c in table else table.add(c) for c in cells]
    return _activation(keys, np.clip(np.array(probs, dtype=float), 0.0, 1.0), subjects)


def _grouped_activation(model: RuleModel, evidence: Evidence, prior: Prior,
                        subjects: Sequence[str], entities: tuple[str, ...], cache: WmcCache
                        ) -> np.ndarray:
    """`score_rule(...).activation` outside the first-order regime (`_grouped_pairs`)."""
    keys, p_obs = _grouped_pairs(model, evidence, prior, subjects, entities, cache)
    return _activation(keys, p_obs, subjects)


def _grouped_pairs(model: RuleModel, evidence: Evidence, prior: Prior, subjects: Sequence[str],
                   entities: tuple[str, ...], cache: WmcCache
                   ) -> tuple[Sequence[tuple[str, ...]], np.ndarray]:
    """The observations and P(antecedent) of each, by the grouped model memoised by the
    multiset of cubes (`WmcCache.grouped`): evidence that differs only in which pairs carry
    which cubes (the same literals about other entities) is one model."""
    keys, uniq, mult, which = canonical(*observations(model.language, entities,
                                                      evidence.values))
    key = (model.rule_id, prior.key, tuple(masks(c) for c in uniq), mult.tobytes())
    p_cube = cache.grouped.get(key)
    if p_cube is None:
        try:
            p_cube = _grouped(model, prior, uniq, mult, len(keys), cache).p_cube
        except TooManyLeaves:
            score = score_rule(model, evidence, prior, subjects, cache)
            return keys, np.array([score.pairs[k] for k in keys], dtype=float)
        cache.grouped[key] = p_cube
    return keys, np.clip(p_cube[which], 0.0, 1.0)


def pair_activation(model: RuleModel, evidence: Evidence, prior: Prior,
                    subjects: Sequence[str], cache: WmcCache | None = None) -> np.ndarray:
    """c(the rule fires with x1 = s and x2 = b) per subject s (rows) and entity b (columns, the
    evidence's entities then the subjects, as `score_rule` orders them), 0 where b = s: the
    probability that the pair's antecedent holds (probability-model.md 7.3 for one pair, the
    hypotheses of a rule whose duty names both: ``MustYield(x, y)``). The same numbers as
    `score_rule(...).pairs`, by the paths of `rule_activation`."""
    cache = cache or WmcCache()
    lang = model.language
    entities = tuple(dict.fromkeys((*evidence.entities, *subjects)))
    out = np.zeros((len(subjects), len(entities)))
    if not lang.pair or len(entities) < 2:
        return out
    m1, m2, duo = _observation_masks(lang, evidence.values)
    if _first_order(lang, entities, m1, m2, duo):
        table = cache.first_order(model, prior)
        if lang.T <= MASK_BITS:
            f, v = _pair_cells(subjects, entities, m1, m2, duo)
            out = np.clip(_lookup(table, f, v), 0.0, 1.0)
            out[np.arange(len(subjects)), [entities.index(x) for x in subjects]] = 0.0
            return out
        listed, cells = _cells(lang, subjects, entities, m1, m2, duo)
        keys: Sequence[tuple[str, ...]] = listed
        p_obs = np.clip(np.array([table[c] if c in table else table.add(c) for c in cells],
                                 dtype=float), 0.0, 1.0)
    else:
        keys, p_obs = _grouped_pairs(model, evidence, prior, subjects, entities, cache)
    row = {x: i for i, x in enumerate(subjects)}
    col = {x: j for j, x in enumerate(entities)}
    for k, p in zip(keys, p_obs.tolist()):
        i = row.get(k[0])
        if i is not None:
            out[i, col[k[1]]] = p
    return out


def _lookup(table: _FirstOrder, f: np.ndarray, v: np.ndarray) -> np.ndarray:
    """P(antecedent | cube) for each cell of the mask matrices (f, v), from the rule's table
    (filled on first use): a dictionary lookup per cell, cheaper than grouping the cells first
    for the few dozen cells of a view."""
    get = table.get
    out = []
    for c in zip(f.ravel().tolist(), v.ravel().tolist()):
        p = get(c)
        out.append(table.add(c) if p is None else p)
    return np.array(out, dtype=float).reshape(f.shape)


Masks = dict[str, tuple[int, int]]
MASK_BITS = 62  # [slots] languages up to this size keep their cubes' masks in int64 arrays


def _pair_cells(rows: Sequence[str], cols: Sequence[str], m1: Masks, m2: Masks,
                duo: dict[tuple[str, str], tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
    """The masks (fixed slots, true slots) of the cube of every pair (row, col), as int64
    matrices: the first place's literals | the second place's | the pair's own."""
    r = {x: i for i, x in enumerate(rows)}
    c = {x: j for j, x in enumerate(cols)}
    f1 = np.array([m1.get(x, (0, 0))[0] for x in rows], dtype=np.int64)
    v1 = np.array([m1.get(x, (0, 0))[1] for x in rows], dtype=np.int64)
    f2 = np.array([m2.get(x, (0, 0))[0] for x in cols], dtype=np.int64)
    v2 = np.array([m2.get(x, (0, 0))[1] for x in cols], dtype=np.int64)
    f = f1[:, None] | f2[None, :]
    v = v1[:, None] | v2[None, :]
    for (a, b), (fd, vd) in duo.items():
        i, j = r.get(a), c.get(b)
        if i is not None and j is not None:
            f[i, j] |= fd
            v[i, j] |= vd
    return f, v


def observations(lang: Language, entities: Sequence[str], values: Values
                 ) -> tuple[tuple[tuple[str, ...], ...], tuple[Cube, ...], np.ndarray,
                            np.ndarray]:
    """`language.distinct(language.observation_cubes(...)[1])` with the observations' keys,
    computed on bit masks: the observations (pairs or entities), the distinct cubes in order of
    first appearance, their multiplicities and the index of each observation's cube."""
    m1, m2, duo = _observation_masks(lang, values)
    if lang.pair and lang.T <= MASK_BITS and len(entities) >= 2:
        keys = tuple(itertools.permutations(entities, 2))
        f, v = _pair_cells(entities, entities, m1, m2, duo)
        off = ~np.eye(len(entities), dtype=bool)  # row-major without the diagonal: the keys
        first: dict[tuple[int, int], int] = {}  # distinct cubes in order of first appearance
        pair_cells = zip(f[off].tolist(), v[off].tolist())
        which = np.fromiter((first.setdefault(c, len(first)) for c in pair_cells),
                            dtype=np.intp, count=len(keys))
        mult = np.bincount(which, minlength=len(first)).astype(float)
        return keys, tuple(cube_of(*c) for c in first), mult, which
    listed, cells = _cells(lang, entities, entities, m1, m2, duo)
    order: dict[tuple[int, int], int] = {}
    which = np.fromiter((order.setdefault(c, len(order)) for c in cells), dtype=np.intp,
                        count=len(cells))
    mult = np.bincount(which, minlength=len(order)).astype(float)
    return tuple(listed), tuple(cube_of(*c) for c in order), mult, which


def _cells(lang: Language, rows: Sequence[str], entities: Sequence[str], m1: Masks, m2: Masks,
           duo: dict[tuple[str, str], tuple[int, int]]
           ) -> tuple[list[tuple[str, ...]], list[tuple[int, int]]]:
    """The observations of the rows, in order ((a, b) for each b != a of the entities, or (a,)
    in a one-variable language), and the masks of their cubes, as Python ints (any T): what
    `_pair_cells` computes in int64 matrices for pair languages of up to `MASK_BITS` slots."""
    none = (0, 0)
    keys: list[tuple[str, ...]] = []
    cells: list[tuple[int, int]] = []
    for a in rows:
        f1, v1 = m1.get(a, none)
        if not lang.pair:
            keys.append((a,))
            cells.append((f1, v1))
            continue
        for b in entities:
            if b != a:
                f2, v2 = m2.get(b, none)
                fd, vd = duo.get((a, b), none)
                keys.append((a, b))
                cells.append((f1 | f2 | fd, v1 | v2 | vd))
    return keys, cells


def _observation_masks(lang: Language, values: Values
                       ) -> tuple[Masks, Masks, dict[tuple[str, str], tuple[int, int]]]:
    """The literals of the evidence as bit masks (fixed slots, true slots): those that an
    entity puts in the first and in the second place of a pair's cube, and those of a pair
    (the pieces `language.observation_cubes` joins into cubes; their slots are disjoint)."""
    where = lang.index
    m1: Masks = {}
    m2: Masks = {}
    duo: dict[tuple[str, str], tuple[int, int]] = {}

    def put(table: dict, key: object, slot: int | None, v: bool) -> None:
        if slot is not None:
            f, t = table.get(key, (0, 0))
            table[key] = (f | 1 << slot, t | (1 << slot if v else 0))

    for (pred, args), v in values.items():
        if len(args) == 1:
            put(m1, args[0], where.get((pred, (1,))), v)
            put(m2, args[0], where.get((pred, (2,))), v)
        elif len(args) == 2:
            a, b = args
            if a == b:
                put(m1, a, where.get((pred, (1, 1))), v)
                put(m2, a, where.get((pred, (2, 2))), v)
            else:
                put(duo, (a, b), where.get((pred, (1, 2))), v)
                put(duo, (b, a), where.get((pred, (2, 1))), v)
    return m1, m2, duo


def _first_order(lang: Language, entities: Sequence[str], m1: Masks, m2: Masks,
                 duo: dict[tuple[str, str], tuple[int, int]]) -> bool:
    """Whether `score_rule` takes the first-order path: some observation, and every cube
    fixes at most T - MEAN_FIELD_FREE slots."""
    most = lang.T - MEAN_FIELD_FREE
    if most < 0:
        return False
    if not lang.pair:
        return bool(entities) and all(m1.get(e, (0, 0))[0].bit_count() <= most
                                      for e in entities)
    if len(entities) < 2:
        return False
    c1 = {e: m1.get(e, (0, 0))[0].bit_count() for e in entities}
    c2 = {e: m2.get(e, (0, 0))[0].bit_count() for e in entities}
    cd = {k: f.bit_count() for k, (f, _) in duo.items()}
    if max(c1.values()) + max(c2.values()) + max(cd.values(), default=0) <= most:
        return True
    return all(c1[a] + c2[b] + cd.get((a, b), 0) <= most
               for a in entities for b in entities if a != b)


def _mean_field(model: RuleModel, prior: Prior, subjects: Sequence[str],
                keys: Sequence[tuple[str, ...]], cubes: Sequence[Cube], mult: np.ndarray,
                which: np.ndarray, cache: WmcCache) -> RuleScore:
    """The fallback when the membership patterns do not fit in `MAX_LEAVES` leaves: to first
    order in 1/|B_t| the dials and soft counts are uniform inside each observation cube, so
    the probability that a pair satisfies the antecedent is its weighted model count given the
    pair's cube (eq:rsdc-equalsplit with equal dials), and the mean width is
    w_bar = rho_unobs K + (1 - rho_unobs) M (each observation implicates one type's worth).
    Flagged `approximate`; the marginal of the evidence is not computed (NaN)."""
    rates = prior.slot_rates(model)
    p_cube = np.array([cache.get(model, prior, masks(c), rates)[1] for c in cubes])
    p_obs = np.clip(p_cube[which], 0.0, 1.0) if len(which) else np.zeros(0)
    K = 2.0 ** model.language.T
    M = len(keys)
    w_bar, rho_u, q = prior.rho0 * K, prior.rho0, 1.0
    for _ in range(100):  # w = rho_u(w) K + (1 - rho_u(w)) M, to a fixed point
        q = float(q_M(prior.lam, min(prior.lam / w_bar, prior.lam), M)) if M else 1.0
        rho_u = float(posterior_dial_unobserved(prior.rho0, q))
        new = max(rho_u * K + (1.0 - rho_u) * M, 1.0)
        if abs(new - w_bar) <= 1e-12 * w_bar:
            break
        w_bar = new
    dials = Dials(w_bar, prior.lam / w_bar, q, rho_u, np.array([rho_u]), 0, w_bar <= 1.0)
    # c(generalization) is 0 to machine precision in a language large enough to need this
    return RuleScore(model.rule_id, tuple(subjects), _activation(keys, p_obs, subjects), 0.0,
                     dials, M, 0, float("nan"), None, dict(zip(keys, p_obs.tolist())),
                     approximate=True)


def singular_probability(model: RuleModel, evidence: Evidence, prior: Prior,
                         key: tuple[str, ...], literals: Cube,
                         cache: WmcCache | None = None) -> float:
    """c(phi | e) of a singular sentence (probability-model.md 7.1): the conjunction
    `literals` (slots of the rule's language) about the named observation `key` (a pair
    ``(a, b)``, or ``(a,)`` in a one-variable language): the posterior predictive mass of its
    cube within the observation's cube, in the same model as the rule's hypotheses."""
    sentence = dataclasses.replace(model, rule_id=f"{model.rule_id}|{literals}",
                                   terms=(Term(tuple(sorted(literals))),))
    score = score_rule(sentence, evidence, prior, key[:1], cache)
    return float(score.pairs[key])


def _activation(keys: Sequence[tuple[str, ...]], p_obs: np.ndarray, subjects: Sequence[str]
                ) -> np.ndarray:
    """c(some pair (e, b) satisfies A) = 1 - prod_b (1 - p_(e,b)), per subject e (the logs
    summed in the order of the pairs, so that every path gives the same numbers)."""
    with np.errstate(divide="ignore"):  # p = 1: log(0) = -inf, no pair can fail
        terms = np.log1p(-p_obs).tolist()
    log_none = dict.fromkeys(subjects, 0.0)
    for key, t in zip(keys, terms):
        if key[0] in log_none:
            log_none[key[0]] += t
    return 0.0 - np.expm1(np.array([log_none[s] for s in subjects], dtype=float))  # no -0.0


def _generalization(p_antecedent: np.ndarray, rho: np.ndarray, log2_sizes: np.ndarray
                    ) -> float:
    """eq:rsdc-genpost for forall (A -> C): F = types with A and not C. C (the duty) is never
    observed, so half of each leaf's A-types are forbidden; no forbidden type is uniquely
    observed, and c = prod_{i in F} (1 - rho_post_i)."""
    f = np.exp2(log2_sizes - 1.0) * p_antecedent
    with np.errstate(divide="ignore", invalid="ignore"):
        log_c = float(np.sum(np.where(f > 0, f * np.log1p(-np.minimum(rho, 1.0)), 0.0)))
    return float(np.exp(log_c)) if np.isfinite(log_c) else 0.0


@dataclass(frozen=True)
class _Implicated:
    """The leaves whose types the evidence implicates (soft count > 0), grouped."""

    sizes: np.ndarray  # types in each implicated leaf
    counts: np.ndarray  # the soft count of each of their types
    r: float  # implicated types
    unimplicated: float  # the other types

    @classmethod
    def of(cls, soft: np.ndarray, log2_sizes: np.ndarray) -> _Implicated:
        sizes = np.exp2(log2_sizes)
        per_type = soft / sizes
        seen = per_type > 0
        return cls(sizes[seen], per_type[seen], float(np.sum(sizes[seen])),
                   float(np.sum(sizes[~seen])))

    def log_L(self, lam: float, lam_w: np.ndarray | float, M: int) -> np.ndarray:
        """eq:rsdc-Lw with the soft counts, for each lambda / w in `lam_w`."""
        lam_w = np.atleast_1d(lam_w)
        per_leaf = gammaln(self.counts[None, :] + lam_w[:, None]) - gammaln(lam_w[:, None])
        return gammaln(lam) - gammaln(lam + M) + per_leaf @ self.sizes


def _log_c_mean_width(soft: np.ndarray, log2_sizes: np.ndarray, dials: Dials, prior: Prior,
                      M: int) -> float:
    """eq:rsdc-softmarg, grouped: every type of a leaf has the same soft count."""
    if M == 0:
        return 0.0
    imp = _Implicated.of(soft, log2_sizes)
    return float(imp.r * np.log(prior.rho0) + imp.log_L(prior.lam, dials.lam_bar, M)[0])


def _log_c_exact(soft: np.ndarray, log2_sizes: np.ndarray, prior: Prior, M: int
                 ) -> float | None:
    """eq:rsdc-expectation with the soft counts: the support holds every implicated type
    (r of them) and J ~ Binomial(|U|, rho0) of the |U| = K - r others, and c(e) =
    rho0^r E_J[L_{r+J}], summed exactly over J when |U| <= EXACT_MAX_UNIMPLICATED (with any
    observation that carries no literal every type is implicated, J = 0, and it is one term).
    For complete observations this is the paper's exact Poisson-binomial sum (exact.py)."""
    if M == 0:
        return 0.0
    imp = _Implicated.of(soft, log2_sizes)
    if imp.unimplicated > EXACT_MAX_UNIMPLICATED:
        return None
    J = np.arange(int(imp.unimplicated) + 1, dtype=float)
    log_pb = binom.logpmf(J, int(imp.unimplicated), prior.rho0)
    logL = imp.log_L(prior.lam, prior.lam / (imp.r + J), M)  # one lambda / w per width
    return float(imp.r * np.log(prior.rho0) + logsumexp(log_pb + logL))
