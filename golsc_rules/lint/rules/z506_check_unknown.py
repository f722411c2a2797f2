"""Z506: A Z3 check gave no answer (a `lint --deep` rule: runs the Z3 checks of `golsc-rules prove`)."""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import DeepLintRule


class CheckUnknown(DeepLintRule):
    """A Z3 check gave no answer.

    ## What it catches
    A check (consistency, conflicts, redundancy, vacuity or equivalence) whose solver call timed out or gave up: its answer is unknown, never passed.

    ## Why it matters
    An unknown is not a proof: the corpus may have the problem the check looks for.

    ## Example
    ```
    golsc-rules prove --timeout 0.001    # every solver call times out
    ```

    ## Fix
    Raise `--timeout`, or lower `--bound` for the bounded checks; if one rule is always the slow one, simplify it.
    """

    code = "Z506"
    name = "check-unknown"
    severity = Severity.WARNING
