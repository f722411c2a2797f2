"""E135: a scene states a conclusion or an action as a fact.

Emitted by `ir/scene.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class NonObservableFact(LintRule):
    """A scene or test case states a conclusion or an action as a fact.

    ## What it catches
    A fact of a scene, or of a test case's `facts`, that has a modality (`MustStop(v1)`,
    `must Stop(v1)`) or is an atom of an action predicate (`Stop(v1)`).

    ## Why it matters
    Scenes report what perception observes; duties, prohibitions and permissions are what the
    rules conclude from it. A scene that states a conclusion tests nothing, and the closure
    would take it as given.

    ## Example
    ```
    {"entities": {"v1": "vehicle"}, "facts": ["FacesRed(v1)", "MustStop(v1)"]}
    ```

    ## Fix
    Remove it from the scene; in a test case, state it as a goal: `expect MustStop(v1)`.
    """

    code = "E135"
    name = "non-observable-fact"
