"""V204: a rule concludes an observable or puts it under a modality.

Emitted by `ir/build.py`, `ir/facts.py`, `ir/vocabulary.py`; this class documents the code and
makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ObservableConclusion(LintRule):
    """A rule concludes an observable predicate, or puts one under a modality.

    ## What it catches
    - a conclusion that is an observable atom, with or without a modality
      (`-> InPathOf(x, y)`, `-> must InPathOf(x, y)`);
    - a modal atom of an observable anywhere in a rule (`must Stopped(y)` in a condition);
    - in facts and goals, an observable written with a modality (`must InPathOf(p1, v1)`).

    ## Why it matters
    Observables are what perception reports; rules never derive them, and only actions carry a
    modality. A rule that concluded an observable would let the rule base contradict the
    sensors.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) -> must InPathOf(x, y)
    ```

    ## Fix
    Conclude an action under a modality (`must Yield(x, y)`); use observables, without a
    modality, in conditions and facts.
    """

    code = "V204"
    name = "observable-conclusion"
