"""R421: the priority declarations of the corpus form a cycle.

Emitted by `ir/priority.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class CyclicPriority(LintRule):
    """The priority declarations put a rule, through other rules, above itself.

    ## What it catches
    A cycle in the relation of every `priority` declaration of the corpus, taken together and
    transitively: `priority A > B` in one file and `priority B > C > A` in another. The
    message names the cycle; the location is the declaration that closes it, which is left out
    of the relation.

    ## Why it matters
    A priority is a strict order (defeasible logic's superiority relation): with a cycle, each
    rule of it would defeat the next and be defeated by the one before, so which conclusion
    holds would depend on the order the declarations were read in.

    ## Example
    ```
    rule GT-101 "Yield to a road user in your path"
      handbook "Right-of-way and intersections > Paths"
      fol forall x, y. InPathOf(y, x) -> must Yield(x, y)

    rule GT-102 "Yield when paths cross"
      handbook "Right-of-way and intersections > Paths"
      fol forall x, y. PathsCross(x, y) -> must Yield(x, y)

    priority GT-101 > GT-102
    priority GT-102 > GT-101
    ```

    ## Fix
    Decide which rule comes first and keep one order.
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

    code = "R421"
    name = "cyclic-priority"
