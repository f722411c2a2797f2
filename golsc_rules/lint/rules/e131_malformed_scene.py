"""E131: a scene does not have the scene layout.

Emitted by `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedScene(LintRule):
    """A scene is not an object with an `entities` object and a `facts` list of strings.

    ## What it catches
    Valid JSON of the wrong shape: a top level that is not an object, `entities` or `facts`
    missing (the location is the start of the file; an empty scene has `"facts": []`), a part of
    the wrong type (`entities` as a list of names, `facts` that is not a list, a fact that is
    not a string such as `["Stopped", "v1"]`: the location is its key), or a key a scene does
    not have (`"fatcs"`, with a did-you-mean; `"views"` and `"rsu"` belong to rounds, read by
    `golsc-rules round`). A scene may also have a `"name"` and a `"description"`.

    ## Why it matters
    A scene names its entities with their sorts, then lists what perception reports about them;
    in any other shape the tools cannot tell entities, sorts and facts apart.

    ## Example
    ```
    {"entities": ["v1", "p1"], "facts": []}
    ```

    ## Fix
    Map each entity to its sort, and write each fact as a string:
    ```
    {"entities": {"v1": "vehicle", "p1": "pedestrian"}, "facts": ["InPathOf(p1, v1)"]}
    ```
    """

    code = "E131"
    name = "malformed-scene"
