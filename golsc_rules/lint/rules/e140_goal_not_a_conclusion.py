"""E140: a test's goal is not a modal atom.

Emitted by `ir/cases.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class GoalNotAConclusion(LintRule):
    """A test's goal is not a conclusion: it has no modality.

    ## What it catches
    An `expect` or `reject` goal in a `*.tests` file that is a plain atom, such as `Stop(v1)`,
    rather than a modal atom (`must Stop(v1)`, `MustStop(v1)`, `must not Overtake(v1, v2)`).

    ## Why it matters
    A test checks what the rules conclude, and rules conclude only modal atoms; a plain atom is
    an observation, which is in the scene or not.

    ## Example
    ```
    test TS-001-pos "Stop for a steady red light"
      entities v1: vehicle
      facts FacesRed(v1)
      expect Stop(v1) by TS-001
    ```

    ## Fix
    Write the modality: `expect must Stop(v1) by TS-001`.
    """

    code = "E140"
    name = "goal-not-a-conclusion"
