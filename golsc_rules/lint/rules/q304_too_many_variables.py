"""Q304: a rule uses more than two variables.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class TooManyVariables(LintRule):
    """A rule uses more than two variables.

    ## What it catches
    A rule with more than two distinct variable names, counted over the prefix, every `exists`
    (or `there is some`), the body, the conclusion and the exception; an `exists` that reuses a
    name of the prefix does not add one. The location is the first use of the third name.

    ## Why it matters
    The corpus stays in the two-variable fragment of first-order logic (the paper's pair
    language): that is what keeps the consistency checks decidable and the closure's cost
    quadratic in the number of entities of a scene.

    ## Example
    ```
    rule RW-900 "Yield to a road user in the same intersection"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y, z. PathsCross(x, y) & In(x, z) & In(y, z) -> must Yield(x, y)
    ```

    ## Fix
    Fold the third participant into a predicate: a monadic one (`AtAllWayStop(x)`) or a dyadic
    one that already says the two share the place; here `PathsCross(x, y)` means that the paths
    conflict inside the area the two share:
    `fol forall x, y. PathsCross(x, y) -> must Yield(x, y)`. Declare such a predicate in the
    vocabulary when none exists.
    """

    code = "Q304"
    name = "too-many-variables"
