"""Solver discipline: every Z3 call has a timeout, and unknown is never read as an answer."""

from __future__ import annotations

import time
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


def new_solver(timeout: float, quantified: bool = False) -> z3.Solver:
    """A solver with a timeout [s] on each check; MBQI for the uninterpreted-sort encoding."""
    s = z3.Solver()
    s.set("timeout", max(1, int(timeout * 1000)))
    if quantified:
        s.set("smt.mbqi", True)
    return s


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
    return Answer("unknown", seconds, solver.reason_unknown())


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
