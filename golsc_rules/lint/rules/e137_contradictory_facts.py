"""E137: a scene states a fact and its negation.

Emitted by `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ContradictoryFacts(LintRule):
    """A scene states a fact and its negation.

    ## What it catches
    A scene (or a test case's facts) with both `P(a, b)` and `~P(a, b)`.

    ## Why it matters
    `~P(a, b)` is a report that the atom is false; a scene that reports both is inconsistent,
    and rules would fire on both readings at once.

    ## Example
    ```
    {"entities": {"v1": "vehicle", "p1": "pedestrian"},
     "facts": ["CanSee(v1, p1)", "~CanSee(v1, p1)"]}
    ```

    ## Fix
    Keep the one perception actually reported.
    """

    code = "E137"
    name = "contradictory-facts"
