"""Fusing several sources' literals into one scene, resolving sensor disagreement safety first.

A round's full-information scene is `fuse(engine, round.sources())`; the roadside unit fuses
the uplink messages it receives the same way. The policy (docs/rounds.md): for each
disagreement, keep the alternative whose closure's Must* duties are a strict superset of the
other's; else the one with more Must* duties; on a tie the positive report (a road user seen
beats one not seen), then the literal more sources reported, then the first in text order.
Disagreements are resolved one by one in their sorted order; a literal the policy kept wins the
later disagreements it is in, and one whose rival was dropped already is kept without a choice.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from golsc_rules.closure.engine import Engine
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Lit
from golsc_rules.ir.rounds import Disagreement, Round, find_disagreements

DUTY_PREFIX = "Must"  # MustYield, MustStop, MustNotEnter ...: the duties the policy protects


@dataclass(frozen=True)
class Resolution:
    """How one disagreement was resolved: the literal kept, those dropped, and why."""

    disagreement: Disagreement
    kept: GroundLiteral
    dropped: tuple[GroundLiteral, ...]
    reason: str  # starts with the case: superset, more-duties, tie-positive, tie-sources,
    # tie-order or earlier (the literal was kept by an earlier resolution)


@dataclass(frozen=True)
class Fusion:
    """The fused facts (first occurrence order, dropped literals removed) and the resolutions."""

    facts: tuple[GroundLiteral, ...]
    disagreements: tuple[Resolution, ...]


def fuse(engine: Engine, sources: Sequence[tuple[str, Sequence[GroundLiteral]]]) -> Fusion:
    """The union of the sources' literals with every disagreement resolved by the policy."""
    union = list(dict.fromkeys(lit for _, lits in sources for lit in lits))
    dropped: set[GroundLiteral] = set()
    kept: set[GroundLiteral] = set()
    out = []
    for d in find_disagreements(engine.vocab, sources):
        res = _resolve(engine, d, [f for f in union if f not in dropped], kept, dropped)
        if not res.reason.startswith("earlier"):
            kept.add(res.kept)  # the policy's choices win the later disagreements they are in
        dropped.update(res.dropped)
        out.append(res)
    return Fusion(tuple(f for f in union if f not in dropped), tuple(out))


def full_scene(engine: Engine, rnd: Round) -> Fusion:
    """The full-information scene of a round: every view and the roadside unit's facts."""
    return fuse(engine, rnd.sources())


def duties(engine: Engine, facts: Sequence[GroundLiteral]) -> frozenset[Lit]:
    """The Must* atoms (must and must-not duties) of the closure of `facts`."""
    return frozenset(a for a in engine.closure(facts).atoms() if a.pred.startswith(DUTY_PREFIX))


def _resolve(engine: Engine, d: Disagreement, facts: list[GroundLiteral],
             kept: set[GroundLiteral], dropped: set[GroundLiteral]) -> Resolution:
    alive = [a for a in d.atoms if a not in dropped]
    locked = [a for a in alive if a in kept]
    if len(alive) == 1:
        return Resolution(d, alive[0], (), "earlier: the other literal was dropped by an "
                          "earlier resolution")
    if len(locked) == 1:
        return Resolution(d, locked[0], tuple(a for a in alive if a != locked[0]),
                          f"earlier: {locked[0]} was kept by an earlier resolution")
    a, b = d.atoms[0], d.atoms[1]
    da = duties(engine, [f for f in facts if f != b])
    db = duties(engine, [f for f in facts if f != a])
    keep, reason = _choose(d, (a, da), (b, db))
    return Resolution(d, keep, tuple(x for x in d.atoms if x != keep), reason)


def _choose(d: Disagreement, first: tuple[GroundLiteral, frozenset[Lit]],
            second: tuple[GroundLiteral, frozenset[Lit]]) -> tuple[GroundLiteral, str]:
    """The policy on two alternatives, each with the duties of the scene that keeps it."""
    (a, da), (b, db) = first, second
    if da > db:
        return a, f"superset: keeping {a} keeps every duty of {b} and adds " + _few(da - db)
    if db > da:
        return b, f"superset: keeping {b} keeps every duty of {a} and adds " + _few(db - da)
    if da != db and len(da) != len(db):
        (win, n), (lose, m) = sorted(((a, len(da)), (b, len(db))), key=lambda x: -x[1])
        return win, f"more-duties: keeping {win} gives {n} Must* duties, keeping {lose} {m}"
    why = "the same duties" if da == db else f"as many duties ({len(da)})"
    positive = [x for x in (a, b) if not x.negated]
    if len(positive) == 1:
        return positive[0], f"tie-positive: {why}; the positive report {positive[0]} is kept"
    na, nb = (len(s) for s in d.sources[:2])
    if na != nb:
        win, n, m = (a, na, nb) if na > nb else (b, nb, na)
        return win, f"tie-sources: {why}; {win} was reported by {n} sources, the other by {m}"
    return a, f"tie-order: {why}, as many sources; {a} is first in text order"


def _few(atoms: frozenset[Lit], limit: int = 3) -> str:
    names = sorted(str(x) for x in atoms)
    more = f" and {len(names) - limit} more" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more
