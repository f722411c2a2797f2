"""E134: a scene's fact string holds more than one literal.

Emitted by `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class OneFactPerString(LintRule):
    """A fact string of a scene holds more than one literal, or none.

    ## What it catches
    A string in a scene's `facts` list that is not exactly one literal: several literals
    separated by commas, or an empty string.

    ## Why it matters
    Each fact is located, checked and reported on its own; a string that holds several facts
    would make every diagnostic about them ambiguous.

    ## Example
    ```
    {"entities": {"v1": "vehicle"}, "facts": ["Stopped(v1), FacesRed(v1)"]}
    ```

    ## Fix
    One literal a string:
    ```
    {"entities": {"v1": "vehicle"}, "facts": ["Stopped(v1)", "FacesRed(v1)"]}
    ```
    """

    code = "E134"
    name = "one-fact-per-string"
