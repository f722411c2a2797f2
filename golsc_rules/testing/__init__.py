"""The corpus regression suite: run test cases (scene + expectations) through the closure engine,
explain failures, measure rule coverage, and render the results (text, JSON, JUnit XML)."""

from golsc_rules.testing.results import CaseResult, GoalResult, ProofStep, SuiteResult
from golsc_rules.testing.runner import run_suite

__all__ = ["CaseResult", "GoalResult", "ProofStep", "SuiteResult", "run_suite"]
