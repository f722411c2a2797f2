"""V202: a predicate is given the wrong number of arguments.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class WrongArity(LintRule):
    """A predicate is given the wrong number of arguments.

    ## What it catches
    An atom with more or fewer arguments than its declaration has, in a rule, an `exclusive`
    constraint, or a fact or goal (of a scene or a test case too). Sort predicates take one
    argument.

    ## Why it matters
    The argument places carry the sorts and the English reading; `PathsCross(x)` has no
    meaning.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x) -> must Yield(x, y)
    ```

    ## Fix
    Give it the declared arguments, in the declared order: `PathsCross(x, y)`.
    """

    code = "V202"
    name = "wrong-arity"
