"""E154: a round or a scene gives an entity, a view or a key twice.

Emitted by `ir/rounds.py` and `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class DuplicateRoundKey(LintRule):
    """A round or a scene gives an entity, a view or a key twice.

    ## What it catches
    The same key twice in one JSON object of a round or a scene: an entity declared twice, two
    views for one vehicle, or two `"views"`, `"rsu"` or `"facts"` parts. The location is the
    second one.

    ## Why it matters
    JSON keeps only the last of the two, so the first view (or the first sort) would be
    dropped without a word.

    ## Example
    ```
    {"entities": {"v1": "vehicle"},
     "views": {"v1": ["Stopped(v1)"], "v1": ["FacesRed(v1)"]}}
    ```

    ## Fix
    Merge the two:
    ```
    {"entities": {"v1": "vehicle"},
     "views": {"v1": ["Stopped(v1)", "FacesRed(v1)"]}}
    ```
    """

    code = "E154"
    name = "duplicate-key"
