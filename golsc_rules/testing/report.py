"""Renderers of a suite run: text (pass/fail per case, proofs, missing steps, coverage),
JSON, and JUnit XML. They return strings; the CLI prints them."""

from __future__ import annotations

import json
import textwrap
import xml.etree.ElementTree as ET

from golsc_rules.testing.results import CaseResult, GoalResult, ProofStep, SuiteResult

_WIDTH = 100  # [characters] wrap width of the uncovered-rule list


def summary_line(result: SuiteResult) -> str:
    return f"{result.passed} passed, {result.failed} failed"


def coverage_lines(result: SuiteResult) -> list[str]:
    lines = [f"coverage: {len(result.exercised)} of {len(result.rule_ids)} rules exercised"]
    if result.uncovered:
        lines.extend(textwrap.wrap("uncovered: " + ", ".join(result.uncovered), _WIDTH,
                                   subsequent_indent="  ", break_on_hyphens=False))
    return lines


def render_text(result: SuiteResult, verbose: bool = False, quiet: bool = False,
                not_run: int = 0) -> str:
    """One line per case; a failure's details always, a pass's proofs with `verbose`; then the
    coverage and the `N passed, N failed` line last. `quiet`: only the failures, the coverage
    count without the uncovered list, and the summary line. `not_run`: cases left out by -x."""
    lines: list[str] = []
    for case in result.cases:
        if not (quiet and case.passed):
            lines.extend(case_lines(case, verbose and not quiet))
    if lines:
        lines.append("")
    lines.extend(coverage_lines(result)[:1] if quiet else coverage_lines(result))
    if not_run:
        lines.append(f"{not_run} not run: stopped at the first failure (-x)")
    lines.append(summary_line(result))
    return "\n".join(lines)


def case_lines(case: CaseResult, verbose: bool) -> list[str]:
    head = f"{'PASS' if case.passed else 'FAIL'} {case.case_id}  {case.title}"
    if case.passed and not verbose:
        return [head]
    lines = [head, f"  at {case.location}"]
    for g in case.goals:
        lines.extend("  " + x for x in goal_lines(g, verbose))
    return lines


def goal_lines(g: GoalResult, verbose: bool) -> list[str]:
    word = "expect" if g.expected else "reject"
    by = f" by {', '.join(g.required)}" if g.required else ""
    if g.passed:
        if not verbose:
            return []
        status = "follows" if g.holds else "does not follow"
        lines = [f"ok {word} {g.goal}{by}: {status}"]
        if g.proof is not None:
            lines.extend("  " + x for x in proof_lines(g.proof))
        return lines
    lines = [f"FAILED {word} {g.goal}{by}: {g.message}"]
    if g.why_not:
        lines.append("  the missing step:")
        lines.extend("    " + x for x in g.why_not)
    if g.proof is not None:
        lines.append("  its derivation:" if not g.expected else "  the proof found:")
        lines.extend("    " + x for x in proof_lines(g.proof))
    return lines


def proof_lines(step: ProofStep) -> list[str]:
    """A proof as an indented tree: the atom and its rule, the premises, the exceptions found
    absent, then the proofs of derived premises."""
    lines = [f"{step.atom} by {step.rule_id}", f"  from {', '.join(step.premises)}"]
    lines.extend(f"  unless (none known): {a}" for a in step.absent)
    for child in step.children:
        lines.extend("  " + x for x in proof_lines(child))
    return lines


# ---- json -------------------------------------------------------------------------------------
def _proof_json(step: ProofStep | None) -> dict[str, object] | None:
    if step is None:
        return None
    return {"atom": step.atom, "rule": step.rule_id, "premises": list(step.premises),
            "absent": list(step.absent), "premise_proofs": [_proof_json(c) for c in step.children]}


def _goal_json(g: GoalResult) -> dict[str, object]:
    return {"goal": g.goal, "expected": g.expected, "follows": g.holds, "passed": g.passed,
            "by": list(g.required), "unused": list(g.unused), "message": g.message,
            "missing": list(g.why_not), "proof": _proof_json(g.proof)}


def render_json(result: SuiteResult) -> str:
    out = {"cases": [{"id": c.case_id, "title": c.title, "location": c.location,
                      "passed": c.passed, "goals": [_goal_json(g) for g in c.goals]}
                     for c in result.cases],
           "summary": {"passed": result.passed, "failed": result.failed},
           "coverage": {"exercised": len(result.exercised), "rules": len(result.rule_ids),
                        "exercised_ids": list(result.exercised),
                        "uncovered": list(result.uncovered)}}
    return json.dumps(out, indent=2, ensure_ascii=False)


# ---- junit ------------------------------------------------------------------------------------
def render_junit(result: SuiteResult, name: str = "golsc-rules") -> str:
    """JUnit XML: one <testcase> per case (classname: the file), a <failure> with the message
    and the details for a failed one. No timings, so the file is deterministic."""
    suite = ET.Element("testsuite", {"name": name, "tests": str(len(result.cases)),
                                     "failures": str(result.failed), "errors": "0",
                                     "skipped": "0"})
    props = ET.SubElement(suite, "properties")
    ET.SubElement(props, "property", {"name": "coverage",
                                      "value": f"{len(result.exercised)}/{len(result.rule_ids)}"})
    ET.SubElement(props, "property", {"name": "uncovered", "value": " ".join(result.uncovered)})
    for case in result.cases:
        path = case.location.rsplit(":", 2)[0]
        el = ET.SubElement(suite, "testcase", {"classname": path, "name": case.case_id,
                                               "file": path})
        if not case.passed:
            failure = ET.SubElement(el, "failure", {"message": case.message, "type": "failure"})
            failure.text = "\n".join(case_lines(case, False))
    suites = ET.Element("testsuites", {"tests": str(len(result.cases)),
                                       "failures": str(result.failed)})
    suites.append(suite)
    ET.indent(suites)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(suites, "unicode") + "\n"
