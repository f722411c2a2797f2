"""R430: a `# noqa` comment suppresses nothing.

Emitted by `lint/noqa.py` (run by `lint/runner.py`); this class documents the code and makes it
selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import LintRule


class UnusedNoqa(LintRule):
    """A `# noqa` comment suppresses nothing on its line.

    ## What it catches
    A `# noqa: CODE` comment on a line where no CODE diagnostic is reported, a blanket `# noqa`
    on a line with no diagnostic at all, a code that does not exist, or `# noqa:` with no code
    (like ruff's RUF100). A code is judged only in a run where its check runs: `# noqa: Z502`
    is not reported by a `lint` without `--deep`, nor a code left out by `--select`,
    `--ignore` or the configuration's per-file ignores.

    ## Why it matters
    A stale suppression hides the next real finding on that line, written after the one it
    was meant for was fixed.

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x. FacesRed(x) -> must Stop(x)  # noqa: Q303
    ```

    ## Fix
    Remove the comment, or the codes in it that no longer apply:
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x. FacesRed(x) -> must Stop(x)
    ```
    """

    code = "R430"
    name = "unused-noqa"
    severity = Severity.WARNING
