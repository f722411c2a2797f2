"""E102: a file contains a NUL byte.

Emitted by `syntax/source.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class BinaryFile(LintRule):
    """A file contains a NUL byte, so it is not a text file.

    ## What it catches
    A rule or vocabulary file with a `0x00` byte anywhere: a file saved as UTF-16 (every other
    byte of plain text is then `0x00`), a compressed archive or a word-processor document given
    the `.rules` or `.vocab` suffix. The location is the first NUL byte.

    ## Why it matters
    Rule and vocabulary files are UTF-8 text; a binary file cannot hold rules, and reading it as
    text would only produce a flood of meaningless syntax errors.

    ## Example
    A `.rules` file exported as "Unicode" (UTF-16) by a Windows editor, or a `.docx` draft of
    the rules renamed to `30-lanes.rules`.

    ## Fix
    Save the file as plain UTF-8 text, or remove it from the corpus folder.
    """

    code = "E102"
    name = "binary-file"
