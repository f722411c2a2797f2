"""Local languages, observation cubes and the grouping of Q-types by membership pattern.

A hypothesis is scored in its own local language (probability-model.md section 1): the
predicate slots of the predicates it mentions, over the ordered pair (x1, x2)
(`eq:predicate-slots`), or over x1 alone for a one-variable hypothesis. A Q-type is an
assignment of every slot (`def:q-sentence`): K = 2^T of them, far too many to list once T
passes 16. Everything the model needs depends on a type only through the observation cubes
(`eq:observation-cube`) that contain it and through the sentences scored, so types are grouped:
`partition` splits the slots that the cubes fix by a decision tree into *leaves*, cubes of
types that lie in exactly the same observation cubes; slots no cube fixes stay free inside a
leaf. Probabilities of a sentence within a leaf are weighted model counts (`wmc`) under
independent slot rates (1/2 each for the symmetric prior, the calibrated base rates otherwise).

Cubes are tuples of ``(slot, value)`` pairs sorted by slot: a conjunction of slot literals.
"""

from __future__ import annotations

import functools
import itertools
import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

Cube = tuple[tuple[int, bool], ...]
Slot = tuple[str, tuple[int, ...]]  # predicate and argument positions: (1,), (2,), (1, 2), (2, 1)

PAIR_PATTERNS: dict[int, tuple[tuple[int, ...], ...]] = {1: ((1,), (2,)), 2: ((1, 2), (2, 1))}
SINGLE_PATTERNS: dict[int, tuple[tuple[int, ...], ...]] = {1: ((1,),), 2: ((1, 1),)}


@dataclass(frozen=True)
class Term:
    """``body & ~(e_1 | e_2 | ...)``: one clause of a rule with its exceptions, over slots."""

    body: Cube
    exceptions: tuple[Cube, ...] = ()


@dataclass(frozen=True)
class Language:
    """The slots of a local language, and whether it is the pair language (x1, x2)."""

    slots: tuple[Slot, ...]
    pair: bool
    index: Mapping[Slot, int] = field(init=False, compare=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", {s: i for i, s in enumerate(self.slots)})

    @property
    def T(self) -> int:
        """The number of predicate slots (`eq:predicate-slots`)."""
        return len(self.slots)

    @classmethod
    def of(cls, predicates: Mapping[str, int], pair: bool, used: frozenset[Slot] = frozenset()
           ) -> Language:
        """The local language of predicates (name -> arity): every slot of each predicate,
        and any other pattern `used` (a reflexive ``R(x1, x1)``)."""
        patterns = PAIR_PATTERNS if pair else SINGLE_PATTERNS
        slots = {(p, pos) for p in predicates for pos in patterns.get(predicates[p], ())}
        return cls(tuple(sorted(slots | used)), pair)


def observation_cubes(lang: Language, entities: Sequence[str],
                      values: Mapping[tuple[str, tuple[str, ...]], bool]
                      ) -> tuple[tuple[tuple[str, ...], ...], tuple[Cube, ...]]:
    """Every observation (ordered pair of distinct entities, or entity) and its cube.

    `values` maps a ground atom ``(pred, args)`` to its reported truth value. M = n(n - 1) pairs
    (or n entities) whatever the evidence holds: a pair with no literal has the empty cube.
    """
    preds = {p for p, _ in lang.slots}
    mono: dict[tuple[int, str], list[tuple[int, bool]]] = {}  # (position, entity) -> literals
    duo: dict[tuple[str, str], list[tuple[int, bool]]] = {}  # (a, b) -> literals
    where = lang.index
    for (pred, args), v in values.items():
        if pred not in preds:
            continue
        if len(args) == 1:
            for p in (1, 2):
                s = where.get((pred, (p,)))
                if s is not None:
                    mono.setdefault((p, args[0]), []).append((s, v))
        elif len(args) == 2:
            _dyadic(where, pred, args, v, mono, duo)
    keys: tuple[tuple[str, ...], ...]
    if lang.pair:
        keys = tuple(itertools.permutations(entities, 2))
        cubes = tuple(tuple(sorted(mono.get((1, a), []) + mono.get((2, b), [])
                                   + duo.get((a, b), []))) for a, b in keys)
    else:
        keys = tuple((e,) for e in entities)
        cubes = tuple(tuple(sorted(mono.get((1, e), []))) for e in entities)
    return keys, cubes


def _dyadic(where: Mapping[Slot, int], pred: str, args: tuple[str, ...], v: bool,
            mono: dict[tuple[int, str], list[tuple[int, bool]]],
            duo: dict[tuple[str, str], list[tuple[int, bool]]]) -> None:
    a, b = args
    if a == b:  # reflexive slots R(x1, x1), R(x2, x2)
        for p, pos in ((1, (1, 1)), (2, (2, 2))):
            s = where.get((pred, pos))
            if s is not None:
                mono.setdefault((p, a), []).append((s, v))
        return
    for key, pos in (((a, b), (1, 2)), ((b, a), (2, 1))):
        s = where.get((pred, pos))
        if s is not None:
            duo.setdefault(key, []).append((s, v))


@dataclass(frozen=True)
class Partition:
    """Leaves of types with one membership pattern across the distinct observation cubes.

    ``leaves[l]``: the slot literals a leaf fixes (its types are every completion of the free
    slots), as bit masks ``(fixed, values)`` (`cube_of` turns one into a cube); ``member[l, c]``: the leaf lies inside distinct cube ``c``; ``cubes[c]`` and
    ``mult[c]``: the distinct cubes and how many observations have each.
    """

    T: int
    leaves: tuple[tuple[int, int], ...]
    member: np.ndarray
    cubes: tuple[Cube, ...]
    mult: np.ndarray

    @property
    def log2_sizes(self) -> np.ndarray:
        """log2 of the number of types in each leaf."""
        return np.array([self.T - f.bit_count() for f, _ in self.leaves], dtype=float)


def distinct(cubes: Sequence[Cube]) -> tuple[tuple[Cube, ...], np.ndarray, np.ndarray]:
    """The distinct cubes in order of first appearance, their multiplicities, and the index of
    each observation's cube."""
    order: dict[Cube, int] = {}
    which = np.empty(len(cubes), dtype=np.intp)
    for t, c in enumerate(cubes):
        which[t] = order.setdefault(c, len(order))
    counts = Counter(which.tolist())
    mult = np.array([counts[i] for i in range(len(order))], dtype=float)
    return tuple(order), mult, which


MAX_LEAVES = 20_000  # the partition gives up past this many leaves (see `TooManyLeaves`)


class TooManyLeaves(Exception):
    """The membership patterns of the cubes do not fit in `MAX_LEAVES` leaves: many
    overlapping cubes can split the types into exponentially many patterns."""


def partition(T: int, cubes: Sequence[Cube], mult: np.ndarray,
              max_leaves: int = MAX_LEAVES) -> Partition:
    """Split the types by membership in `cubes` (a decision tree on the slots they fix).

    A node is a partial assignment with the cubes it has not yet decided; a leaf decides
    every cube. Branching takes the lowest unassigned slot of the first undecided cube, so the
    leaves come out in one fixed order. Cubes and assignments are bit masks (fixed slots,
    their values) for speed. Raises `TooManyLeaves` past `max_leaves`.
    """
    cube_masks = [masks(c) for c in cubes]
    leaves: list[tuple[int, int]] = []
    inside: list[list[int]] = []
    stack: list[tuple[int, int, tuple[int, ...], tuple[int, ...]]] = [
        (0, 0, tuple(range(len(cubes))), ())]
    while stack:
        fixed, vals, undecided, ins = stack.pop()
        still = []
        ins_l = list(ins)
        for c in undecided:
            cf, cv = cube_masks[c]
            if (vals ^ cv) & cf & fixed:
                continue  # contradicts the node: no type of it is in the cube
            if cf & ~fixed:
                still.append(c)
            else:
                ins_l.append(c)
        if not still:
            leaves.append((fixed, vals))
            inside.append(ins_l)
            if len(leaves) > max_leaves:
                raise TooManyLeaves(f"more than {max_leaves} membership patterns")
            continue
        open_ = cube_masks[still[0]][0] & ~fixed
        bit = open_ & -open_
        rest = tuple(still)
        stack.append((fixed | bit, vals, rest, tuple(ins_l)))  # popped second: value False
        stack.append((fixed | bit, vals | bit, rest, tuple(ins_l)))
    member = np.zeros((len(leaves), len(cubes)), dtype=bool)
    for li, ins_c in enumerate(inside):
        member[li, ins_c] = True
    return Partition(T, tuple(leaves), member, tuple(cubes), np.asarray(mult, dtype=float))


def masks(cube: Cube) -> tuple[int, int]:
    """A cube as bit masks: the slots it fixes, and which of them it makes true."""
    fixed = vals = 0
    for s, v in cube:
        fixed |= 1 << s
        if v:
            vals |= 1 << s
    return fixed, vals


def cube_of(fixed: int, vals: int) -> Cube:
    """The cube of bit masks: the fixed slots and their values."""
    out = []
    while fixed:
        bit = fixed & -fixed
        s = bit.bit_length() - 1
        out.append((s, bool(vals & bit)))
        fixed ^= bit
    return tuple(out)


# ---- weighted model counting ------------------------------------------------------------------
def cube_mass(cube: Cube, rates: np.ndarray | Sequence[float]) -> float:
    """The probability of a cube under independent slot rates (rates[s] = P(slot s true))."""
    out = 1.0
    for s, v in cube:
        out *= rates[s] if v else 1.0 - rates[s]
    return out


def wmc(terms: Sequence[Term], given: Cube, rates: np.ndarray | Sequence[float],
        memo: dict[tuple[Cube, ...], float] | None = None) -> float:
    """P(t_1 | t_2 | ... | given) under independent slot rates: inclusion-exclusion over the
    terms (a rule has at most a few clauses), each conjunction of terms a single term.
    `memo` keeps P(no exception holds) of exception components between calls with the same
    rates (one memo per rule and prior)."""
    g = dict(given)
    r = rates.tolist() if isinstance(rates, np.ndarray) else list(rates)
    m: dict[tuple[Cube, ...], float] = {} if memo is None else memo
    total = 0.0
    for sign, term in _inclusion_exclusion(tuple(terms)):
        total += sign * _term_probability(term, g, r, m)
    return min(1.0, max(0.0, total))


@functools.lru_cache(maxsize=4096)
def _inclusion_exclusion(terms: tuple[Term, ...]) -> tuple[tuple[float, Term | None], ...]:
    """The signed conjunctions of every non-empty subset of the terms (made once per rule)."""
    return tuple((1.0 if r % 2 else -1.0, _conjoin(combo))
                 for r in range(1, len(terms) + 1)
                 for combo in itertools.combinations(terms, r))


def _conjoin(terms: Sequence[Term]) -> Term | None:
    body: dict[int, bool] = {}
    for t in terms:
        for s, v in t.body:
            if body.setdefault(s, v) != v:
                return None
    exc = tuple(dict.fromkeys(e for t in terms for e in t.exceptions))
    return Term(tuple(sorted(body.items())), exc)


def _term_probability(term: Term | None, given: dict[int, bool], rates: Sequence[float],
                      memo: dict[tuple[Cube, ...], float]) -> float:
    """P(body & no exception | given): the body's free literals times the probability that
    no exception holds, exceptions split into components that share no slot."""
    if term is None:
        return 0.0
    fixed = dict(given)
    p = 1.0
    for s, v in term.body:
        a = fixed.get(s)
        if a is None:
            p *= rates[s] if v else 1.0 - rates[s]
            fixed[s] = v
        elif a != v:
            return 0.0
    residual = []
    for e in term.exceptions:
        rest = _residual(e, fixed)
        if rest is None:
            continue
        if not rest:
            return 0.0
        residual.append(rest)
    for comp in _components(residual):
        p *= _none_holds(tuple(comp), rates, memo)
    return p


def _residual(cube: Cube, fixed: dict[int, bool]) -> Cube | None:
    """The cube's literals not yet decided; None if `fixed` contradicts it."""
    out = []
    for s, v in cube:
        a = fixed.get(s)
        if a is None:
            out.append((s, v))
        elif a != v:
            return None
    return tuple(out)


def _components(cubes: list[Cube]) -> list[list[Cube]]:
    """Group cubes that share slots (transitively)."""
    groups: list[tuple[set[int], list[Cube]]] = []
    for c in cubes:
        slots = {s for s, _ in c}
        joined = [g for g in groups if g[0] & slots]
        merged_slots, merged = set(slots), [c]
        for g in joined:
            merged_slots |= g[0]
            merged += g[1]
            groups.remove(g)
        groups.append((merged_slots, merged))
    return [g[1] for g in groups]


def _none_holds(cubes: tuple[Cube, ...], rates: Sequence[float],
                memo: dict[tuple[Cube, ...], float]) -> float:
    """P(no cube holds), Shannon expansion on the most shared slot (memoised)."""
    if not cubes:
        return 1.0
    if len(cubes) == 1:
        return 1.0 - cube_mass(cubes[0], rates)
    found = memo.get(cubes)
    if found is not None:
        return found
    found = memo[cubes] = _shannon(cubes, rates, memo)
    return found


def _shannon(cubes: tuple[Cube, ...], rates: Sequence[float],
             memo: dict[tuple[Cube, ...], float]) -> float:
    counts = Counter(s for c in cubes for s, _ in c)
    slot = min(counts, key=lambda s: (-counts[s], s))
    out = 0.0
    for v in (True, False):
        rest: list[Cube] = []
        dead = False
        for c in cubes:
            r = _residual(c, {slot: v})
            if r is None:
                continue
            if not r:
                dead = True
                break
            rest.append(r)
        if not dead:
            w = rates[slot] if v else 1.0 - rates[slot]
            out += w * math.prod(_none_holds(tuple(g), rates, memo) for g in _components(rest))
    return out
