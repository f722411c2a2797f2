"""V207: a conclusion has no modality.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ConclusionWithoutModality(LintRule):
    """A conclusion names an action without a modality.

    ## What it catches
    A conclusion that is a plain atom of an action predicate, such as `-> Yield(x, y)`, without
    `must`, `must not`, `may` or `should` (or a modal name like `MustYield`).

    ## Why it matters
    Rules conclude duties, prohibitions, permissions and advice, and each of these is handled
    differently by the closure and the consistency checks; a bare action says none of them.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) -> Yield(x, y)
    ```

    ## Fix
    Write the modality: `must Yield(x, y)` (a duty), `must not Overtake(x, y)` (a
    prohibition), `may Proceed(x)` (a permission) or `should Slow(x)` (advice).
    """

    code = "V207"
    name = "conclusion-without-modality"
