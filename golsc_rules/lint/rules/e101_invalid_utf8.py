"""E101: a file is not valid UTF-8.

Emitted by `syntax/source.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class InvalidUtf8(LintRule):
    """A file is not valid UTF-8 text.

    ## What it catches
    A rule or vocabulary file with a byte sequence that is not UTF-8, typically a file saved as
    Latin-1 or Windows-1252 by an editor or copied from a word processor. The message gives the
    first bad byte and its offset; the location is where it occurs. A UTF-8 byte-order mark at
    the start is accepted and dropped.

    ## Why it matters
    Every file is read as UTF-8. Guessing another encoding could silently change the words of
    titles, notes and English sentences, and the Unicode operators (`∀`, `∧`, `→`) would not be
    recognised.

    ## Example
    A rule whose title was typed as `"Yield at the café corner"` in an editor set to Latin-1:
    the `é` is stored as the single byte `0xe9`, which is not UTF-8.

    ## Fix
    Save the file as UTF-8 (most editors have an encoding menu), or convert it:
    `iconv -f latin1 -t utf-8 old.rules > new.rules`.
    """

    code = "E101"
    name = "invalid-utf8"
