"""Q301: a variable of a FOL rule is not quantified.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnquantifiedVariable(LintRule):
    """A variable of a FOL rule is bound neither by `forall` nor by `exists`.

    ## What it catches
    A lower-case name in an atom of a `fol` formula that is not in the rule's `forall` prefix
    and not bound by an enclosing `exists`. Rules have no constants, so a name like `p1`, or a
    variable missing from the prefix, is an error rather than an entity. Each variable is
    reported once. English rules are not affected: every variable of a sentence that no
    `there is some` binds is universally quantified.

    ## Why it matters
    A free variable leaves the rule without a meaning: it is not clear whether it should hold
    for every entity, for some entity, or for one particular entity.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x. Vehicle(x) & PathsCross(x, y) -> must Yield(x, y)
    ```

    ## Fix
    Add the variable to the prefix, `forall x, y.`, or bind it where it is used:
    `exists y. ...`.
    """

    code = "Q301"
    name = "unquantified-variable"
