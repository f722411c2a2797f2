"""Z503: A rule concludes nothing the other rules do not (a `lint --deep` rule: runs the Z3 checks of `golsc-rules prove`)."""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import DeepLintRule


class RedundantRule(DeepLintRule):
    """A rule concludes nothing the other rules do not.

    ## What it catches
    A rule such that, in every valid scene of up to `--bound` entities, everything it derives is also derived by other rules (named in the message): removing it changes no closure.

    ## Why it matters
    A redundant rule is dead weight: it hides which rule really applies, and an edit to it changes nothing, which surprises its author.

    ## Example
    ```
    rule TT-001 "Yield to a pedestrian in the path"
      handbook "Pedestrians and crosswalks > Crosswalks"
      fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)
    rule TT-002 "Turning, yield to a pedestrian in the path"
      handbook "Pedestrians and crosswalks > Crosswalks"
      fol forall x, y. Vehicle(x) & TurningLeft(x) & Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)
    ```

    ## Fix
    Remove the rule (cite its handbook section on the rule that covers it), or make it say what the others do not.
    """

    code = "Z503"
    name = "redundant-rule"
    severity = Severity.WARNING
