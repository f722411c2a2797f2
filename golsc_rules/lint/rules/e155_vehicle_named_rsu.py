"""E155: a vehicle with a view is named `rsu`.

Emitted by `ir/rounds.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class VehicleNamedRsu(LintRule):
    """A vehicle with a view is named `rsu`.

    ## What it catches
    A view whose vehicle is called `rsu`, the name rounds and fusion give the roadside unit
    among the sources of a fact.

    ## Why it matters
    Disagreements and fusion results name who reported each fact; a vehicle called `rsu`
    could not be told apart from the roadside unit.

    ## Example
    ```
    {"entities": {"rsu": "vehicle"},
     "views": {"rsu": ["Stopped(rsu)"]}}
    ```

    ## Fix
    Rename the vehicle; the roadside unit's own facts go in `"rsu"`:
    ```
    {"entities": {"v1": "vehicle"},
     "views": {"v1": ["Stopped(v1)"]}}
    ```
    """

    code = "E155"
    name = "vehicle-named-rsu"
