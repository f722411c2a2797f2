"""Result records of a suite run: proofs, goal outcomes, case outcomes, the suite and coverage."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ProofStep:
    """One derivation: the atom, its rule, the ground premises, the exceptions found absent,
    and the proofs of the premises that are themselves conclusions."""

    atom: str
    rule_id: str
    premises: tuple[str, ...]
    absent: tuple[str, ...]
    children: tuple[ProofStep, ...] = ()

    def rule_ids(self) -> tuple[str, ...]:
        """Every rule the proof uses, in first-use order."""
        out = [self.rule_id]
        for child in self.children:
            out.extend(child.rule_ids())
        return tuple(dict.fromkeys(out))


@dataclass(frozen=True)
class GoalResult:
    """One expectation: `expect` (must follow, optionally `by` rules) or `reject` (must not)."""

    goal: str
    expected: bool
    holds: bool
    required: tuple[str, ...] = ()
    proof: ProofStep | None = None
    unused: tuple[str, ...] = ()  # required rules that no proof found uses
    why_not: tuple[str, ...] = ()  # for a goal that does not follow: the missing steps

    @property
    def passed(self) -> bool:
        return self.holds == self.expected and not self.unused

    @property
    def message(self) -> str:
        """One line saying what went wrong ('' for a pass)."""
        if self.passed:
            return ""
        if self.expected and not self.holds:
            return f"expected {self.goal} to follow, but it does not"
        if not self.expected:
            return f"expected {self.goal} not to follow, but it does"
        return (f"{self.goal} follows, but no proof uses {', '.join(self.unused)}")


@dataclass(frozen=True)
class CaseResult:
    """A case and the outcome of each of its goals."""

    case_id: str
    title: str
    location: str
    goals: tuple[GoalResult, ...]

    @property
    def passed(self) -> bool:
        return all(g.passed for g in self.goals)

    @property
    def message(self) -> str:
        return "; ".join(g.message for g in self.goals if not g.passed)


@dataclass(frozen=True)
class SuiteResult:
    """Every case, and the rule coverage: which corpus rules some followed `expect` goal's proof
    uses."""

    cases: tuple[CaseResult, ...]
    rule_ids: tuple[str, ...]
    exercised: tuple[str, ...]

    @property
    def passed(self) -> int:
        return sum(1 for c in self.cases if c.passed)

    @property
    def failed(self) -> int:
        return len(self.cases) - self.passed

    @property
    def uncovered(self) -> tuple[str, ...]:
        done = set(self.exercised)
        return tuple(r for r in self.rule_ids if r not in done)
