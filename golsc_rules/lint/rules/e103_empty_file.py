"""E103: a rule file is empty.

Emitted by `ir/corpus.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class EmptyFile(LintRule):
    """A rule file is empty: it holds no text at all.

    ## What it catches
    A `.rules` file that is empty or holds only whitespace. (A file that holds only comments is
    not reported: it parses, to no rules.) Vocabulary files are not checked.

    ## Why it matters
    An empty rule file is usually a save that went wrong or a placeholder that was never filled;
    without this check it would pass silently, and the rules meant to be in it would be missing
    from every proof and report.

    ## Example
    A file created with `touch corpus/rules/40-parking.rules` and never written.

    ## Fix
    Add the file's `rule` blocks, or remove the file.
    """

    code = "E103"
    name = "empty-file"
