"""V208: something other than an observable atom is negated.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class NegatedNonObservable(LintRule):
    """A negation applies to something other than one observable atom.

    ## What it catches
    `~` (also `not`, `¬`; in English `it is not the case that`) in a body or exception over a
    modal atom (`~must Yield(y, x)`), over a compound formula (`~(A & B)`) or over an
    `exists`.

    ## Why it matters
    `~` is explicit negation: it holds when perception reports the atom false. Conclusions are
    never reported, and a negated compound has no report to match. "Is not known" is what an
    exception (`unless`) says.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) & ~must Yield(y, x) -> must Yield(x, y)
    ```

    ## Fix
    State it as an exception: `PathsCross(x, y) -> must Yield(x, y) unless must Yield(y, x)`;
    push a negation down to the atoms: `~A | ~B` for `~(A & B)`.
    """

    code = "V208"
    name = "negated-non-observable"
