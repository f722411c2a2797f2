"""V215: the sort hierarchy has a cycle.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class SortCycle(LintRule):
    """The sort hierarchy has a cycle: a sort is, through its parents, its own ancestor.

    ## What it catches
    Sorts whose `<` parents lead back to where they started (`a < b`, `b < a`). The first sort
    of the cycle found is reported, and its parent is dropped so that loading can go on.

    ## Why it matters
    The hierarchy must be a forest: subsorts, sort compatibility and the sort predicates of
    facts are all computed by walking up the parents.

    ## Example
    ```
    sort tram < streetcar "tram"
    sort streetcar < tram "streetcar"
    ```

    ## Fix
    Decide which sort is the more general one and declare it with the other parent, or with
    none: `sort streetcar < rail_vehicle "streetcar"`.
    """

    code = "V215"
    name = "sort-cycle"
