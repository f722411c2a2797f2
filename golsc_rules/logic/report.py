"""Report records of the corpus checks and queries (frozen, JSON-ready; no solver objects)."""

from __future__ import annotations

from dataclasses import dataclass, field

from golsc_rules.errors import Span
from golsc_rules.logic.verdict import SZS, Verdict

CHECKS = ("consistency", "conflicts", "redundancy", "vacuity", "equivalence")
CODES = {"consistency": "Z501", "conflicts": "Z502", "redundancy": "Z503", "vacuity": "Z504",
         "equivalence": "Z505", "timeout": "Z506"}


@dataclass(frozen=True)
class Witness:
    """A scene in the format of golsc_rules/ir/scene.py (sort facts implied by the entities)."""

    entities: tuple[tuple[str, str], ...]
    facts: tuple[str, ...]

    def to_json(self) -> dict[str, object]:
        return {"entities": dict(self.entities), "facts": list(self.facts)}


@dataclass(frozen=True)
class Finding:
    """One result worth a diagnostic: a problem (code Z501-Z505) or an unknown (Z506)."""

    check: str
    code: str
    message: str
    verdict: Verdict
    rules: tuple[str, ...]
    spans: tuple[Span | None, ...] = ()
    witness: Witness | None = None
    detail: tuple[tuple[str, object], ...] = ()
    help: str = ""

    def to_json(self) -> dict[str, object]:
        out: dict[str, object] = {
            "check": self.check, "code": self.code, "message": self.message,
            "verdict": self.verdict.to_json(), "rules": list(self.rules),
            "locations": [str(s) if s else None for s in self.spans], "help": self.help}
        if self.witness is not None:
            out["witness"] = self.witness.to_json()
        out.update(dict(self.detail))
        return out


@dataclass(frozen=True)
class Resolution:
    """Two rules whose conclusions exclude each other and that fire together in some scene,
    where the priority `higher > lower` defeats the lower one's conclusion: not a conflict."""

    higher: str
    lower: str
    constraint: str

    def __str__(self) -> str:
        return f"{self.higher} > {self.lower}: {self.constraint}"

    def to_json(self) -> dict[str, object]:
        return {"higher": self.higher, "lower": self.lower, "constraint": self.constraint}


@dataclass(frozen=True)
class CheckResult:
    """One check over the corpus: what was asked, what was found, what stayed unknown."""

    check: str
    asked: int
    findings: tuple[Finding, ...]
    unknown: tuple[Finding, ...]
    seconds: float
    encoding: str
    notes: tuple[str, ...] = field(default=())
    resolved: tuple[Resolution, ...] = field(default=())  # conflicts: what priorities resolve

    @property
    def passed(self) -> bool:
        return not self.findings and not self.unknown

    @property
    def status(self) -> str:
        if self.findings:
            return "failed"
        return "unknown" if self.unknown else "passed"

    def to_json(self) -> dict[str, object]:
        return {"check": self.check, "status": self.status, "asked": self.asked,
                "seconds": round(self.seconds, 3), "encoding": self.encoding,
                "findings": [f.to_json() for f in self.findings],
                "unknown": [f.to_json() for f in self.unknown], "notes": list(self.notes),
                "resolved": [r.to_json() for r in self.resolved]}


@dataclass(frozen=True)
class Report:
    """Every check run on a corpus."""

    results: tuple[CheckResult, ...]
    seconds: float
    rules: int

    @property
    def passed(self) -> bool:
        return all(r.passed for r in self.results)

    @property
    def findings(self) -> tuple[Finding, ...]:
        return tuple(f for r in self.results for f in (*r.findings, *r.unknown))

    def to_json(self) -> dict[str, object]:
        return {"rules": self.rules, "seconds": round(self.seconds, 3), "passed": self.passed,
                "checks": [r.to_json() for r in self.results]}


def timeout_finding(check: str, what: str, verdict: Verdict, rules: tuple[str, ...],
                    spans: tuple[Span | None, ...]) -> Finding:
    """Z506: a check whose answer stayed unknown (never read as passed or failed)."""
    word = "timed out" if verdict.status is SZS.TIMEOUT else "gave up"
    if "resource limit" in verdict.reason:  # SZS files Z3's rlimit under Timeout too
        word = "ran out of its resource limit"
    return Finding(check, CODES["timeout"], f"{check}: the solver {word} on {what}; the answer is "
                   "unknown", verdict, rules, spans,
                   help="raise --timeout (or --rlimit), or lower --bound for the bounded checks")


def deep_diagnostics(corpus: object, code: str) -> list[tuple[str, Span | None, str]]:
    """(message, span, help) of every finding with this code, from the checks run once per
    corpus (for the `lint --deep` rules Z501-Z506; imports z3 only when called)."""
    from golsc_rules.errors import GolscError
    from golsc_rules.logic.checks import cached_report

    try:
        report = cached_report(corpus)  # type: ignore[arg-type]
    except GolscError:
        return []  # the corpus has errors that plain lint reports
    out = []
    for f in report.findings:
        if f.code != code:
            continue
        span = next((s for s in f.spans if s is not None), None)
        text = f"{f.message} [{f.verdict.describe()}]"
        if f.witness is not None:
            import json
            text += f"; witness scene: {json.dumps(f.witness.to_json())}"
        out.append((text, span, f.help))
    return out
