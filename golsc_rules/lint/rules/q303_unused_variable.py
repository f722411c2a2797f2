"""Q303: a variable is quantified but never used.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import LintRule


class UnusedVariable(LintRule):
    """A variable of the `forall` prefix is never used.

    ## What it catches
    A variable in a FOL rule's `forall` prefix that no atom of the rule mentions (outside an
    `exists` that binds the same name again).

    ## Why it matters
    It does not change what the rule means, but it counts toward the two-variable limit (Q304),
    and it usually means that a condition was lost while the rule was edited.

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x, y. FacesRed(x) -> must Stop(x)
    ```

    ## Fix
    Remove it from the prefix (`forall x.`), or add the condition that was meant to use it.
    """

    code = "Q303"
    name = "unused-variable"
    severity = Severity.WARNING
