"""E142: a test case states no expectation.

Emitted by `ir/cases.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class TestWithoutExpectation(LintRule):
    """A test case has no `expect` and no `reject` line.

    ## What it catches
    A `test` block in a `*.tests` file with a scene but no goal.

    ## Why it matters
    A test without a goal always passes: it checks nothing.

    ## Example
    ```
    test TS-001-pos "Stop for a steady red light"
      entities v1: vehicle
      facts FacesRed(v1)
    ```

    ## Fix
    Add `expect GOAL` (the goal must follow) or `reject GOAL` (it must not):
    `expect must Stop(v1) by TS-001`.
    """

    code = "E142"
    name = "test-without-expectation"
