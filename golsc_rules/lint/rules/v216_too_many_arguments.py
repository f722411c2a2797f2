"""V216: a predicate is declared with more than two arguments.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class TooManyArguments(LintRule):
    """A predicate is declared with more than two arguments.

    ## What it catches
    An `observable` or `action` with three or more argument sorts.

    ## Why it matters
    The language has monadic and dyadic predicates only, so that every rule stays in the
    two-variable fragment (see Q304).

    ## Example
    ```
    observable Between(road_user, road_user, road_user)
      reads "{1} is between {2} and {3}"
      means "the first is between the other two"
    ```

    ## Fix
    Fold the third argument into the predicate's meaning, e.g. a dyadic `Occludes(x, y)` ("x
    blocks the view of y") instead of a view line between three road users.
    """

    code = "V216"
    name = "too-many-arguments"
