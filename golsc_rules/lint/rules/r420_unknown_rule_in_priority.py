"""R420: a priority declaration names a rule the corpus does not have.

Emitted by `ir/priority.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnknownRuleInPriority(LintRule):
    """A `priority` declaration names a rule id that no rule of the corpus has.

    ## What it catches
    An id in `priority A > B > C` that is not the id of a rule in any rule file of the corpus.
    The help line suggests the closest id the corpus has.

    ## Why it matters
    A priority says which rule's conclusion defeats which; an id that names no rule orders
    nothing, and usually is a typo that leaves the intended order out: the two rules it was
    meant to order then conflict, or a hand-written exception is still needed.

    ## Example
    ```
    rule GT-101 "Yield to a road user in your path"
      handbook "Right-of-way and intersections > Paths"
      fol forall x, y. InPathOf(y, x) -> must Yield(x, y)

    priority GT-101 > GT-110
    ```

    ## Fix
    Write the id of a rule of the corpus (`golsc-rules list` shows them all).
    ```
    rule GT-101 "Yield to a road user in your path"
      handbook "Right-of-way and intersections > Paths"
      fol forall x, y. InPathOf(y, x) -> must Yield(x, y)

    rule GT-102 "Yield when paths cross"
      handbook "Right-of-way and intersections > Paths"
      fol forall x, y. PathsCross(x, y) -> must Yield(x, y)

    priority GT-101 > GT-102
    ```
    """

    code = "R420"
    name = "unknown-rule-in-priority"
