"""Z502: Two rules with exclusive conclusions fire in one scene (a `lint --deep` rule: runs the Z3 checks of `golsc-rules prove`)."""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import DeepLintRule


class ConflictingRules(DeepLintRule):
    """Two rules with exclusive conclusions fire in one scene.

    ## What it catches
    A pair of rules whose conclusions exclude each other (a declared `exclusive` over conclusions, or the built-in must A / must not A and may A / must not A) and that some valid scene triggers together, with the closure's reading (completion and exceptions) over scenes of up to `--bound` entities. The diagnostic gives a minimal witness scene that `golsc-rules closure --facts` replays.

    ## Why it matters
    The closure would tell a road user two incompatible things at once; the corpus states priorities with exceptions, so a conflict is a missing exception.

    ## Example
    ```
    rule TT-001 "Yield to a pedestrian in the path"
      handbook "Pedestrians and crosswalks > Crosswalks"
      fol forall x, y. Vehicle(x) & InPathOf(y, x) -> must Yield(x, y)
    rule TT-002 "Vehicles inside the intersection go first"
      handbook "Right-of-way and intersections > Inside"
      fol forall x, y. Stopped(x) & InPathOf(y, x) -> must Yield(y, x)
    ```

    ## Fix
    Give the lower-priority rule an exception naming the condition of the other (`unless Stopped(y)`), or narrow one rule's conditions.
    """

    code = "Z502"
    name = "conflicting-rules"
    severity = Severity.ERROR
