"""SZS verdicts of solver calls, with the encoding bound each verdict was reached under."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class SZS(str, Enum):
    """SZS status names (TPTP's ontology) of the answers the logic layer gives."""

    THEOREM = "Theorem"                         # the conjecture follows
    COUNTER_SATISFIABLE = "CounterSatisfiable"  # some model makes the conjecture false
    SATISFIABLE = "Satisfiable"                 # the formulas have a model
    UNSATISFIABLE = "Unsatisfiable"             # the formulas have no model
    TIMEOUT = "Timeout"                         # the solver ran out of time
    GAVE_UP = "GaveUp"                          # the solver answered unknown for another reason

    @property
    def known(self) -> bool:
        return self not in (SZS.TIMEOUT, SZS.GAVE_UP)


@dataclass(frozen=True)
class Verdict:
    """One answer: its SZS status, the bound it holds under, and how long it took.

    ``bound`` is None for the uninterpreted-sort encoding (an answer about every scene, of any
    size) and k for the finite-domain encoding (an answer about scenes of at most k entities).
    """

    status: SZS
    bound: int | None
    seconds: float
    reason: str = ""

    @property
    def known(self) -> bool:
        return self.status.known

    @property
    def scope(self) -> str:
        if self.bound is None:
            return "unbounded"
        return f"scenes of up to {self.bound} entit{'y' if self.bound == 1 else 'ies'}"

    def describe(self) -> str:
        text = f"{self.status.value} ({self.scope})"
        return text + (f": {self.reason}" if self.reason else "")

    def to_json(self) -> dict[str, object]:
        return {"szs": self.status.value, "bound": self.bound, "scope": self.scope,
                "seconds": round(self.seconds, 4), "reason": self.reason}


def unknown_status(reason: str) -> SZS:
    """Z3's reason_unknown -> Timeout or GaveUp (never a proved status)."""
    low = reason.lower()
    return SZS.TIMEOUT if any(w in low for w in ("timeout", "canceled", "cancelled",
                                                 "resource")) else SZS.GAVE_UP
