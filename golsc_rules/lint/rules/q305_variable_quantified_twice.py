"""Q305: a variable is bound twice in one rule.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class VariableQuantifiedTwice(LintRule):
    """A variable is bound twice in one rule.

    ## What it catches
    A name repeated in the `forall` prefix (`forall x, x.`), or an `exists` (in English,
    `there is some y such that`) that binds a variable the rule already uses or binds.

    ## Why it matters
    The inner variable shadows the outer one: the rule then says something other than it seems
    to, since the inner `y` is another entity than the outer `y`.

    ## Example
    ```
    rule RW-900 "Yield when paths cross and there is a hazard"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) & (exists y. Hazard(y, x)) -> must Yield(x, y)
    ```

    ## Fix
    If the inner variable is meant to be the same entity, drop its `exists`:
    `PathsCross(x, y) & Hazard(y, x)`. If it is another entity, the rule needs a third variable,
    which the language does not allow (Q304): fold it into a predicate.
    """

    code = "Q305"
    name = "variable-quantified-twice"
