"""E136: a fact or goal names an undeclared entity.

Emitted by `ir/cases.py`, `ir/scene.py`; this class documents the code and makes it selectable
(no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnknownEntity(LintRule):
    """A fact or goal names an entity that the scene or test case does not declare.

    ## What it catches
    An argument of a fact (in a scene or a test case) or of a test's goal that is not one of
    the declared entities.

    ## Why it matters
    An undeclared entity has no sort, so the fact cannot be checked, and usually it is a typo
    for a declared one (`p1` for `ped1`).

    ## Example
    ```
    {"entities": {"v1": "vehicle"}, "facts": ["InPathOf(p1, v1)"]}
    ```

    ## Fix
    Declare the entity with its sort, `"p1": "pedestrian"`, or correct the name.
    """

    code = "E136"
    name = "unknown-entity"
