"""R410: a formula does not have the shape of a rule.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedRuleShape(LintRule):
    """A formula does not have the shape `forall ... . BODY -> HEAD`.

    ## What it catches
    - a formula that, after its `forall` prefix, is not an implication (a conjunction, a lone
      atom);
    - `forall` anywhere but at the start of the rule (inside the body or the exception);
    - a conclusion that is not modal atoms joined by `&`: a disjunction, a negation, or a
      nested implication (`->` groups to the right, so `A -> B -> must C(x)` concludes
      `B -> must C(x)`).

    ## Why it matters
    Every back end (closure, Z3, the probability engine) reads a rule as conditions that, when
    they hold, oblige, forbid, permit or advise actions; a formula of another shape has no such
    reading.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) -> must Yield(x, y) | must Stop(x)
    ```
    and
    ```
    rule RW-901 "Yield to a hazard when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) -> Hazard(y, x) -> must Yield(x, y)
    ```

    ## Fix
    Write one implication with the conditions before `->`: `PathsCross(x, y) & Hazard(y, x) ->
    must Yield(x, y)`. Move disjunctions and negations into the body or an exception, split a
    rule with alternative conclusions into several rules, and put every variable in the prefix.
    """

    code = "R410"
    name = "malformed-rule-shape"
