"""E139: a scene's facts break a `never` or `constraint` declaration of the vocabulary.

Emitted by `ir/scene.py` (scenes, test cases and each view of a round); this class documents
the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ConstraintFacts(LintRule):
    """A scene's facts break a `never` or `constraint` declaration of the vocabulary.

    ## What it catches
    Facts of a scene, of a test case or of one view of a round that together match every
    literal of an integrity constraint, for some values of its variables: with
    `never FacesDarkSignal(x) & CrossTraffic(y, x) & FacesRed(y)`, the facts
    `FacesDarkSignal(v1)`, `CrossTraffic(v2, v1)` and `FacesRed(v2)`. A literal `~P(x)` matches
    a reported-false fact; `constraint A(x) -> B(x)` is `never A(x) & ~B(x)`, so it is broken
    by A reported true and B reported false (B unknown is fine). The location is the last of
    the facts; the message names the declaration. Facts of different sources of a round that
    break a two-literal constraint only together are sensor disagreement, which fusion
    resolves, not this error.

    ## Why it matters
    The constraints state what cannot happen, and the Z3 checks assume them; a scene that
    breaks one is a perception error, or the constraint is wrong, and either way conclusions
    drawn from it cannot be trusted.

    ## Example
    ```
    {"entities": {"v1": "vehicle", "v2": "vehicle"},
     "facts": ["FacesDarkSignal(v1)", "CrossTraffic(v2, v1)", "FacesRed(v2)"]}
    ```

    ## Fix
    Correct the scene; if the scene is right, correct or remove the constraint.
    """

    code = "E139"
    name = "constraint-facts"
