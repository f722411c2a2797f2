"""F001: formatting would change what a file says.

Emitted by `fmt.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class FormatChangesMeaning(LintRule):
    """The formatter's output would not read back as the same file, so the file was left alone.

    ## What it catches
    `golsc-rules fmt` prints each file in the canonical layout, parses the result again and
    compares it with the original: the same rules with the same fields, the same formulas (as
    trees), the same English words and the same comments in the same order. When anything
    differs, it reports F001 and does not write the file. The file itself is valid (it parsed):
    the diagnostic reports a bug in the formatter, caught before it could do harm. `fmt` counts
    such a file among those that "could not be parsed".

    ## Why it matters
    A formatter that changed what a rule says, or dropped a comment, would corrupt the corpus
    silently in a commit that is supposed to change only whitespace.

    ## Example
    A file for which the canonical printer would drop a comment, print one twice, or print a
    formula that parses to a different tree.

    ## Fix
    Report it as a bug, with the file. The file's rules still load and lint normally; format it
    by hand meanwhile.
    """

    code = "F001"
    name = "format-changes-meaning"
