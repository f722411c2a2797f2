"""V201: a predicate is not declared in the vocabulary.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnknownPredicate(LintRule):
    """A predicate is not declared in the vocabulary.

    ## What it catches
    An atom whose name is none of the vocabulary's observables, actions or sort predicates, nor
    a modal name of a declared action (`MustYield`, `MustNotOvertake`, `MayProceed`,
    `ShouldSlow`): in a rule, in an `exclusive` constraint, or in a fact or goal (of a scene or
    a test case too). The help line
    suggests the closest declared name.

    ## Why it matters
    The vocabulary gives every predicate its argument sorts, its English reading and its
    meaning; an undeclared name has none of these, so the rule cannot be checked, rendered or
    used.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathCross(x, y) -> must Yield(x, y)
    ```

    ## Fix
    Correct the name (`PathsCross`; `docs/vocabulary.md` lists them all), or declare the
    predicate in a `.vocab` file.
    """

    code = "V201"
    name = "unknown-predicate"
