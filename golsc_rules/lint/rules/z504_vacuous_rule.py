"""Z504: A rule that can never fire (a `lint --deep` rule: runs the Z3 checks of `golsc-rules prove`)."""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import DeepLintRule


class VacuousRule(DeepLintRule):
    """A rule that can never fire.

    ## What it catches
    A rule that fires in no valid scene of up to `--bound` entities: its premises clash with the sorts or exclusions, a derived premise is never concluded together with the others, or its exception holds whenever its premises do. For a rule with observable premises only and no exception the verdict holds for scenes of any size.

    ## Why it matters
    A rule that never fires is never applied: the duty it was written for is silently missing from every closure.

    ## Example
    ```
    rule TT-001 "Stopped and proceeding"
      handbook "Right-of-way and intersections > Stops"
      fol forall x. Vehicle(x) & Pedestrian(x) -> must Stop(x)   # disjoint vehicle, pedestrian
    ```

    ## Fix
    Drop the condition that clashes with the others, or fix the exception or the rules its premises rely on.
    """

    code = "Z504"
    name = "vacuous-rule"
    severity = Severity.WARNING
