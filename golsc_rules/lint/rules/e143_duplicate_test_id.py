"""E143: two test cases share an id.

Emitted by `ir/cases.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class DuplicateTestId(LintRule):
    """Two test cases have the same id.

    ## What it catches
    A `test ID` that an earlier test case, in any `*.tests` file, already uses. The second case
    is not loaded.

    ## Why it matters
    Test reports name cases by id; with two cases under one id, a failure cannot be traced to
    its case, and the second case never runs.

    ## Example
    ```
    test TS-001-pos "Stop for a steady red light"
      entities v1: vehicle
      facts FacesRed(v1)
      expect must Stop(v1) by TS-001

    test TS-001-pos "Stop for a red light, another vehicle"
      entities v2: vehicle
      facts FacesRed(v2)
      expect must Stop(v2)
    ```

    ## Fix
    Give the second case its own id, e.g. `TS-001-pos-2`.
    """

    code = "E143"
    name = "duplicate-test-id"
