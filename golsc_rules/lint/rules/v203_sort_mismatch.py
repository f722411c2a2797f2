"""V203: a variable is used with sorts that no entity can have together.

Emitted by `ir/scene.py`, `ir/sorts.py`; this class documents the code and makes it selectable
(no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class SortMismatch(LintRule):
    """A variable is used with two sorts that no entity can have together.

    ## What it catches
    Every argument place of a predicate has a sort, and a variable takes the sort of each place
    it fills (a sort predicate such as `Vehicle(x)` narrows it too). Over `&` the sorts meet:
    when two of them are declared disjoint (or have disjoint ancestors), the variable can stand
    for no entity, and the error is at the second use. Over `|` they widen to the nearest common
    ancestor (`Motorcycle(y) | Cyclist(y)` makes `y` a road user). Negated atoms and the
    exception must fit the sorts of the rest of the rule but never narrow them, and a variable
    bound by `exists` has sorts of its own. Subsorts are fine: a variable used as a `road_user`
    and as a `vehicle` is a vehicle.

    In a scene or test case, the same code reports a fact whose entity's declared sort does not
    fit the argument place (`Directs(v1, p1)` with `v1` a vehicle).

    ## Why it matters
    Such a rule can never fire. Almost always an argument order is swapped or the wrong
    variable was written.

    ## Example
    ```
    rule TS-900 "Obey a traffic officer"
      handbook "Traffic signals > Solid red"
      fol forall x, y. Vehicle(x) & Directs(x, y) -> must Obey(x, y)
    ```
    (`Directs(officer, road_user)`: its first argument is the officer, and vehicles and
    officers are disjoint).

    ## Fix
    Put the arguments in the declared order (`Directs(y, x)`), or use another variable or
    another predicate. `docs/vocabulary.md` gives each predicate's argument sorts.
    """

    code = "V203"
    name = "sort-mismatch"
