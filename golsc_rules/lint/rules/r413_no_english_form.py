"""R413: a rule has no structured-English form.

Emitted by `render/english.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class NoEnglishForm(LintRule):
    """A rule cannot be written in structured English.

    ## What it catches
    A rule whose body or exception has `->` or `<->` inside a condition. Structured English
    has only `and`, `or`, `it is not the case that` and `there is some`, so the renderer cannot
    print such a rule. The code is raised when a rule is rendered in English, not by `lint`:
    `golsc-rules show ID --as english` then reports that the rule has no English form and
    exits with status 1, and the `english` field of `--as json` is null.

    ## Why it matters
    Every rule should be reviewable in English next to its handbook text; an implication inside
    a condition is also rarely what was meant (it holds whenever its left side does not).

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) & (Oncoming(y, x) -> Hazard(y, x)) -> must Yield(x, y)
    ```
    lints clean, but `golsc-rules show RW-900 --as english` cannot print it.

    ## Fix
    Rewrite the condition with `&`, `|` and `~` (mind that `~` is explicit negation: `A -> B`
    is not `~A | B` for facts nobody reported), or split the rule in two.
    """

    code = "R413"
    name = "no-english-form"
