"""V219: a `never` or `constraint` declaration that is not over observables of one or two entities.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedConstraint(LintRule):
    """A `never` or `constraint` declaration is not over observables of one or two entities.

    ## What it catches
    An integrity constraint with an action (`never Stop(x) & Proceed(x)`), a negated sort
    predicate (`~Vehicle(x)`: scenes never report one), only sort predicates (that is a
    `disjoint` declaration), or more than two variables.

    ## Why it matters
    A constraint says which reported facts cannot hold together; every scene is checked
    against it and the Z3 checks assume it, grounded over every pair of entities. Duties that
    exclude each other are an `exclusive` over modal atoms, and a constraint over three road
    users is grounded over every triple.

    ## Example
    ```
    never Stop(x) & Proceed(x)
    never CrossTraffic(x, y) & CrossTraffic(y, z) & FacesRed(z)
    ```

    ## Fix
    Write `exclusive must Stop(x), must Proceed(x)` for duties; state a constraint with at
    most two variables.
    """

    code = "V219"
    name = "malformed-constraint"
