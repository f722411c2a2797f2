"""E150: a round file does not have the shape of a round.

Emitted by `ir/rounds.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedRound(LintRule):
    """A round file does not have the shape of a round.

    ## What it catches
    A round that is not a JSON object with an `"entities"` object and a `"views"` object
    (vehicle -> list of fact strings), an optional `"rsu"` list and optional `"name"` and
    `"description"` strings: a missing or mistyped part, a view or `"rsu"` that is not a list,
    a fact that is not a string, or a key a round does not have (a scene's `"facts"` among
    them). Malformed JSON is E130, as for scenes.

    ## Why it matters
    What a vehicle perceives is read from its view; a part that cannot be read would be
    silently missing from the round and from every closure computed from it.

    ## Example
    ```
    {"entities": {"v1": "vehicle", "p1": "pedestrian"},
     "views": {"v1": "InPathOf(p1, v1)"}}
    ```

    ## Fix
    Give each view a list of fact strings:
    ```
    {"entities": {"v1": "vehicle", "p1": "pedestrian"},
     "views": {"v1": ["InPathOf(p1, v1)"]}}
    ```
    """

    code = "E150"
    name = "malformed-round"
