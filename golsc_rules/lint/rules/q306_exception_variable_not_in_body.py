"""Q306: the exception uses a variable that the condition does not bind.

Emitted by `ir/build.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class ExceptionVariableNotInBody(LintRule):
    """The exception uses a variable that the condition does not bind.

    ## What it catches
    A variable that occurs free in the `unless` part but not in the body (the part before `->`,
    or before `then` in English); occurring in the conclusion does not count (Q302 is then
    reported as well). A variable bound inside the exception, by `exists` or `there is some`,
    is fine.

    ## Why it matters
    A universal variable in an exception means "for every y": the rule below would fire for
    every `y` that does not direct `x`, so an officer directing `x` would not stop it. What is
    meant is "unless some officer directs x".

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x, y. FacesRed(x) -> must Stop(x) unless Directs(y, x)
    ```
    or, in English:
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      english "If x faces a red light, then x must stop, unless y directs x."
    ```

    ## Fix
    Bind the variable inside the exception:
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x. FacesRed(x) -> must Stop(x) unless exists y. Officer(y) & Directs(y, x)
      english "If x faces a red light, then x must stop, unless there is some y such that
            (a traffic officer y directs x)."
    ```
    """

    code = "Q306"
    name = "exception-variable-not-in-body"
