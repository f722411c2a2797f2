"""V217: a side of an exclusive constraint has the wrong modality.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ExclusiveModalityMismatch(LintRule):
    """A side of an `exclusive` constraint has a modality that does not fit its predicate.

    ## What it catches
    In `exclusive A, B`, an action without a modality (`Stop(x)`) or an observable with one
    (`must Stopped(x)`).

    ## Why it matters
    Constraints on actions are about what rules conclude (`must Stop(x)` and `must Proceed(x)`
    never hold together); constraints on observables are about what perception reports. An
    action without a modality, or an observable with one, is neither.

    ## Example
    ```
    exclusive Stop(x), Proceed(x)
    ```

    ## Fix
    Write the modality of each action side, `exclusive must Stop(x), must Proceed(x)`, and
    none on observables: `exclusive ArrivedBefore(x, y), ArrivedBefore(y, x)`.
    """

    code = "V217"
    name = "exclusive-modality-mismatch"
