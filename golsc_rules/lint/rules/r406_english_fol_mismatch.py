"""R406: a rule's English and FOL forms disagree.

Emitted by `ir/corpus.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class EnglishFolMismatch(LintRule):
    """A rule's English and FOL forms do not say the same thing.

    ## What it catches
    A rule with both `fol` and `english` whose two forms build different IR: other variables,
    conditions, conclusions or exception. The comparison is structural, so the same conditions
    in a different order also count as a difference. The FOL form is the one loaded.

    ## Why it matters
    Reviewers read the English, the tools use the FOL: when they differ, the rule that was
    reviewed is not the rule that runs.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. Vehicle(x) & PathsCross(x, y) -> must Yield(x, y)
      english "If x is a vehicle and the paths of x and y cross, then x must yield to y,
            unless y is a hazard to x."
    ```
    (the English form has an exception that the FOL form lacks).

    ## Fix
    Make both state the same conditions in the same order. `golsc-rules show RW-900 --as
    english` prints the FOL form in structured English, ready to paste.
    """

    code = "R406"
    name = "english-fol-mismatch"
