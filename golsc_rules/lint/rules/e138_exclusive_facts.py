"""E138: a scene's facts break an exclusive constraint.

Emitted by `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ExclusiveFacts(LintRule):
    """A scene's facts break an `exclusive` constraint of the vocabulary.

    ## What it catches
    Two facts of a scene (or of a test case) that an observable `exclusive` constraint says
    never hold together, such as `ArrivedBefore(v1, v2)` and `ArrivedBefore(v2, v1)`. The
    location is the constraint in the vocabulary; a symmetric constraint reports the pair once
    in each direction.

    ## Why it matters
    The constraints state what cannot happen; a scene that breaks one is a perception error, or
    the constraint is wrong, and either way conclusions drawn from it cannot be trusted.

    ## Example
    ```
    {"entities": {"v1": "vehicle", "v2": "vehicle"},
     "facts": ["ArrivedBefore(v1, v2)", "ArrivedBefore(v2, v1)"]}
    ```

    ## Fix
    Correct the scene; if the scene is right, correct or remove the constraint.
    """

    code = "E138"
    name = "exclusive-facts"
