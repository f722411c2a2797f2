"""E141: a test names a rule that does not exist.

Emitted by `ir/cases.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnknownRuleInTest(LintRule):
    """A test's `by` names a rule that the corpus does not have.

    ## What it catches
    A rule id after `by` in an `expect` line that is not the id of a loaded rule. The help
    line suggests the closest id.

    ## Why it matters
    `by` says which rules a proof of the goal must use; a wrong id makes the test check
    nothing about the rule it was written for.

    ## Example
    ```
    test TS-001-pos "Stop for a steady red light"
      entities v1: vehicle
      facts FacesRed(v1)
      expect must Stop(v1) by TS-099
    ```

    ## Fix
    Correct the id (`by TS-001`), or remove `by` when any proof will do.
    """

    code = "E141"
    name = "unknown-rule-in-test"
