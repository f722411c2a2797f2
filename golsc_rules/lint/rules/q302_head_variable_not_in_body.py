"""Q302: a variable of the conclusion does not occur in the condition.

Emitted by `ir/build.py`, `ir/program.py`; this class documents the code and makes it selectable
(no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class HeadVariableNotInBody(LintRule):
    """A variable of the conclusion does not occur in the condition.

    ## What it catches
    A variable in a conclusion atom that no atom of the body (the part before `->`, or before
    `then` in English) mentions. Occurring only in the exception does not count. The back ends
    also report it for a variable that one alternative (`|`) of the condition leaves unbound.

    ## Why it matters
    Nothing in the rule says who that variable is, so the rule would bind it to every entity of
    the scene: "x must yield to y" for every road user and every place. Such a rule is unsafe:
    the closure cannot ground it without enumerating everything, and what it concludes is
    almost never what the handbook says.

    ## Example
    ```
    rule RW-900 "Yield at an uncontrolled intersection"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. Vehicle(x) & AtUncontrolledIntersection(x) -> must Yield(x, y)
    ```

    ## Fix
    Add the condition that says who the variable is, e.g. `& PathsCross(x, y)`, or remove it
    from the conclusion.
    """

    code = "Q302"
    name = "head-variable-not-in-body"
