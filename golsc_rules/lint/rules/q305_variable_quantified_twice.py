"""Q305: a variable is quantified twice in the prefix.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class VariableQuantifiedTwice(LintRule):
    """A variable is quantified twice in a rule's `forall` prefix.

    ## What it catches
    A name repeated in the `forall` prefix of a FOL rule (`forall x, x.`). An `exists` inside
    the rule may reuse a name of the prefix: the inner variable is a new one, the usual idiom
    of the two-variable fragment, so `unless exists y. Officer(y) & Directs(y, x)` is fine in a
    rule over `x` and `y`.

    ## Why it matters
    A repeated name is a typo: the rule binds one variable where two were probably meant, and
    what it then says about the second is lost or reported elsewhere.

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x, x. FacesRed(x) -> must Stop(x)
    ```

    ## Fix
    Name each variable of the prefix once: `forall x.`, or `forall x, y.` when two were meant.
    """

    code = "Q305"
    name = "variable-quantified-twice"
