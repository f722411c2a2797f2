"""E133: an entity is given an undeclared sort.

Emitted by `ir/cases.py`, `ir/scene.py`; this class documents the code and makes it selectable
(no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnknownEntitySort(LintRule):
    """An entity of a scene or test case is given a sort that the vocabulary does not declare.

    ## What it catches
    An entity whose sort (the value in a scene's `entities`, the name after `:` in a test
    case) is not a sort of the vocabulary. The help line suggests the closest sort.

    ## Why it matters
    An entity's sort gives it its sort facts (a `school_bus` is also a `LargeVehicle`, a
    `Vehicle` and a `RoadUser`) and decides which predicates can take it; without one, the
    entity is dropped and every fact about it fails too.

    ## Example
    ```
    {"entities": {"v1": "car"}, "facts": []}
    ```

    ## Fix
    Use a declared sort, `"v1": "vehicle"`; `docs/vocabulary.md` lists them.
    """

    code = "E133"
    name = "unknown-entity-sort"
