"""E152: a round has a view for an entity that is not a vehicle.

Emitted by `ir/rounds.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ViewOfNonVehicle(LintRule):
    """A round has a view for an entity that is not a vehicle.

    ## What it catches
    A key of `"views"` declared with a sort that is not `vehicle` or one of its subsorts: a
    pedestrian, a cyclist, an officer or a place.

    ## Why it matters
    Views are what connected vehicles send up to the roadside unit; a pedestrian or a place
    sends nothing, so a view for one describes a round that cannot happen.

    ## Example
    ```
    {"entities": {"v1": "vehicle", "p1": "pedestrian"},
     "views": {"p1": ["InPathOf(p1, v1)"]}}
    ```

    ## Fix
    Put the facts in the view of a vehicle that perceives them, or in `"rsu"` (the roadside
    unit's own sensors):
    ```
    {"entities": {"v1": "vehicle", "p1": "pedestrian"},
     "views": {"v1": ["InPathOf(p1, v1)"]}}
    ```
    """

    code = "E152"
    name = "view-of-non-vehicle"
