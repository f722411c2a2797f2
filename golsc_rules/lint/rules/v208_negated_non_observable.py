"""V208: something other than an observable atom is negated.

Emitted by `ir/build.py`, `ir/program.py`; this class documents the code and makes it selectable
(no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class NegatedNonObservable(LintRule):
    """A negation applies to something other than one observable atom.

    ## What it catches
    `~` (also `not`, `¬`; in English `it is not the case that`) in a body or exception over a
    modal atom (`~must Yield(y, x)`), over a compound formula (`~(A & B)`) or over an
    `exists`. The back ends also report a negation that reaches anything but an observable
    atom through `->` or `<->`.

    ## Why it matters
    `~` is explicit negation: it holds when perception reports the atom false. Conclusions are
    never reported, and a negated compound has no report to match. "Is not known" is what an
    exception (`unless`) says.

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x. FacesRed(x) & ~(EmergencyVehicle(x) & EmergencyMode(x)) -> must Stop(x)
    ```

    ## Fix
    Say "unless this is known" with an exception:
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x. FacesRed(x) -> must Stop(x) unless EmergencyVehicle(x) & EmergencyMode(x)
    ```
    or, for explicit negation, push it down to the atoms (`~A | ~B` for `~(A & B)`). An
    exception that names a conclusion (`unless must Yield(y, x)`) must be stratified (R414).
    """

    code = "V208"
    name = "negated-non-observable"
