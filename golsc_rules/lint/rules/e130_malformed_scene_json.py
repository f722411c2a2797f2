"""E130: a scene file is not valid JSON.

Emitted by `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedSceneJson(LintRule):
    """A scene file is not valid JSON.

    ## What it catches
    A scene whose text JSON cannot read: a trailing comma, single quotes, a comment, a missing
    brace or bracket. The location is where the JSON parser stopped.

    ## Why it matters
    Nothing of the scene can be read, so nothing can be derived from it.

    ## Example
    ```
    {"entities": {"v1": "vehicle",}, "facts": []}
    ```

    ## Fix
    Write strict JSON: double quotes, no trailing commas, no comments:
    ```
    {"entities": {"v1": "vehicle"}, "facts": []}
    ```
    """

    code = "E130"
    name = "malformed-scene-json"
