"""E151: a round has a view for an entity it does not declare.

Emitted by `ir/rounds.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ViewOfUndeclaredEntity(LintRule):
    """A round has a view for an entity it does not declare.

    ## What it catches
    A key of `"views"` that is not a key of `"entities"`, usually a misspelt or forgotten
    vehicle.

    ## Why it matters
    A view is what one vehicle perceives; without the vehicle's sort the round cannot give it
    its sort facts, and the vehicle's own duties would never be derived from its view.

    ## Example
    ```
    {"entities": {"v1": "vehicle"},
     "views": {"v2": ["Stopped(v1)"]}}
    ```

    ## Fix
    Declare the vehicle:
    ```
    {"entities": {"v1": "vehicle", "v2": "vehicle"},
     "views": {"v2": ["Stopped(v1)"]}}
    ```
    """

    code = "E151"
    name = "view-of-undeclared-entity"
