"""Z501: The rules cannot all hold together (a `lint --deep` rule: runs the Z3 checks of `golsc-rules prove`)."""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import DeepLintRule


class InconsistentRules(DeepLintRule):
    """The rules cannot all hold together.

    ## What it catches
    Rules that, read classically with the vocabulary's sorts and integrity constraints, have no model in a world with one road user or place of each sort. The diagnostic names a minimal unsatisfiable core of rule ids (`golsc-rules prove --check consistency`).

    ## Why it matters
    An inconsistent rule set concludes duties that exclude each other whatever happens: no driver can obey it, and every back end that reads it classically proves anything.

    ## Example
    ```
    rule TT-001 "Stop"
      handbook "Right-of-way and intersections > Stops"
      fol forall x. Vehicle(x) -> must Stop(x)
    rule TT-002 "Go"
      handbook "Right-of-way and intersections > Stops"
      fol forall x. Vehicle(x) -> must Proceed(x)   # exclusive must Stop(x), must Proceed(x)
    ```

    ## Fix
    Give one of the rules in the core an exception (`unless ...`) or a narrower condition.
    """

    code = "Z501"
    name = "inconsistent-rules"
    severity = Severity.ERROR
