"""R412: a rule has no formula.

Emitted by `ir/corpus.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MissingFormula(LintRule):
    """A rule has neither a `fol` nor an `english` form.

    ## What it catches
    A `rule` block with an id, a title and citations, but no `fol FORMULA` and no
    `english "SENTENCE"` line.

    ## Why it matters
    Without a formula the rule says nothing: it is not loaded, and nothing can be derived from
    it, but its id and citation suggest that the handbook section is covered.

    ## Example
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      note "to be written"
    ```

    ## Fix
    Add `fol FORMULA` or `english "SENTENCE"` (or both, saying the same thing); or remove the
    block until the rule is written.
    """

    code = "R412"
    name = "missing-formula"
