"""Solver discipline: every Z3 call has a timeout, and unknown is never read as an answer."""

from __future__ import annotations

import math
import time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import z3

from golsc_rules.logic.verdict import SZS, Verdict, unknown_status

DEFAULT_TIMEOUT = 10.0  # [s] per solver call
DEFAULT_BOUND = 4       # entities in the finite-domain encoding


@dataclass(frozen=True)
class Answer:
    """One `check()`: sat, unsat or unknown, how long it took, and Z3's reason when unknown."""

    result: str  # "sat", "unsat" or "unknown"
    seconds: float
    reason: str = ""

    def satisfiability(self, bound: int | None, reason: str = "") -> Verdict:
        """Read as "do these formulas have a model?"."""
        status = {"sat": SZS.SATISFIABLE, "unsat": SZS.UNSATISFIABLE}.get(
            self.result, unknown_status(self.reason))
        return Verdict(status, bound, self.seconds, reason or self._why())

    def validity(self, bound: int | None, reason: str = "") -> Verdict:
        """Read as "does the conjecture follow?" (the formulas assert its negation)."""
        status = {"sat": SZS.COUNTER_SATISFIABLE, "unsat": SZS.THEOREM}.get(
            self.result, unknown_status(self.reason))
        return Verdict(status, bound, self.seconds, reason or self._why())

    def _why(self) -> str:
        return self.reason if self.result == "unknown" else ""


def new_solver(timeout: float, quantified: bool = False, rlimit: int = 0) -> z3.Solver:
    """A solver with a timeout [s] on each check (and a resource limit when rlimit > 0, for
    answers that do not depend on the machine's speed); MBQI for the uninterpreted sort."""
    s = z3.Solver()
    limit(s, timeout, rlimit)
    if quantified:
        s.set("smt.mbqi", True)
    return s


def limit(solver: z3.Solver, timeout: float, rlimit: int = 0) -> None:
    """Set the per-check timeout [s] (none when infinite: `prove --rlimit` alone) and, when
    positive, Z3's resource limit, which Z3 counts per check and which does not depend on the
    machine's speed or load."""
    if math.isfinite(timeout):
        solver.set("timeout", max(1, int(timeout * 1000)))
    if rlimit > 0:
        solver.set("rlimit", rlimit)
        if not math.isfinite(timeout):
            _RLIMIT_ONLY[solver] = rlimit


# Solvers whose only budget is the resource limit: their "canceled" can only mean the limit
# was hit (Z3 says "canceled" when it is hit in preprocessing), and the report says so.
_RLIMIT_ONLY: weakref.WeakKeyDictionary[z3.Solver, int] = weakref.WeakKeyDictionary()


def check(solver: z3.Solver, assumptions: Sequence[z3.BoolRef] = ()) -> Answer:
    """Run one check; a Z3 exception (e.g. an interrupt) counts as unknown."""
    start = time.perf_counter()
    try:
        res = solver.check(*assumptions)
    except z3.Z3Exception as exc:
        return Answer("unknown", time.perf_counter() - start, f"z3 error: {exc}")
    seconds = time.perf_counter() - start
    if res == z3.sat:
        return Answer("sat", seconds)
    if res == z3.unsat:
        return Answer("unsat", seconds)
    reason = solver.reason_unknown()
    if solver in _RLIMIT_ONLY and "resource" not in reason and "cancel" in reason:
        reason = f"resource limit exceeded (--rlimit {_RLIMIT_ONLY[solver]})"
    return Answer("unknown", seconds, reason)


def minimize_core(solver: z3.Solver, core: list[z3.BoolRef],
                  fixed: Sequence[z3.BoolRef] = ()) -> tuple[list[z3.BoolRef], float]:
    """Deletion-based minimization of an unsat core: drop each literal the rest stays unsat
    without. Returns a subset-minimal core (or the core so far if a check gives up)."""
    seconds = 0.0
    kept = list(core)
    i = 0
    while i < len(kept):
        trial = kept[:i] + kept[i + 1:]
        ans = check(solver, [*fixed, *trial])
        seconds += ans.seconds
        if ans.result == "unsat":
            smaller = {str(c) for c in solver.unsat_core()}
            kept = [c for c in trial if str(c) in smaller] or trial
        else:
            i += 1
    return kept, seconds


_FRESH = [0]


def assume(solver: z3.Solver, formula: z3.BoolRef) -> z3.BoolRef:
    """A fresh literal implying the formula, to ask for the formula as an assumption."""
    _FRESH[0] += 1
    lit = z3.Bool(f"q!{_FRESH[0]}")
    solver.add(z3.Implies(lit, formula))
    return lit


def cover(solver: z3.Solver, goals: dict[str, z3.BoolRef], fixed: Sequence[z3.BoolRef] = ()
          ) -> tuple[dict[str, Answer], dict[str, Answer], dict[str, Answer]]:
    """Decide which goals some model satisfies, asking for any undecided goal at once.

    Returns (met, never, unknown): the goals a model satisfies (with the sat answer), those no
    model satisfies (with the final unsat answer) and those left unknown. A conflict-free or
    redundancy-free corpus costs one check."""
    undecided = dict(goals)
    met: dict[str, Answer] = {}
    while undecided:
        ans = check(solver, [*fixed, assume(solver, z3.Or(list(undecided.values())))])
        if ans.result == "unsat":
            return met, {k: ans for k in undecided}, {}
        if ans.result == "unknown":
            never, unknown = _one_by_one(solver, undecided, fixed, met)
            return met, never, unknown
        model = solver.model()
        for k in [k for k, f in undecided.items() if z3.is_true(model.eval(f, True))]:
            met[k] = ans
            del undecided[k]
    return met, {}, {}


def _one_by_one(solver: z3.Solver, goals: dict[str, z3.BoolRef], fixed: Sequence[z3.BoolRef],
                met: dict[str, Answer]) -> tuple[dict[str, Answer], dict[str, Answer]]:
    never: dict[str, Answer] = {}
    unknown: dict[str, Answer] = {}
    for k, f in goals.items():
        ans = check(solver, [*fixed, assume(solver, f)])
        {"sat": met, "unsat": never}.get(ans.result, unknown)[k] = ans
    return never, unknown
