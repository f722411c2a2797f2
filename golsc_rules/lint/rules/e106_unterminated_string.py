"""E106: a quoted string has no closing quote.

Emitted by `syntax/errors.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnterminatedString(LintRule):
    r"""A quoted string has no closing quote, or contains a backslash.

    ## What it catches
    A `"` at which no string can be read: no further `"` follows in the file, or the text up to
    the next `"` contains a backslash. Strings cannot contain `"` or `\` at all: `\"` is not
    an escape. Because strings may span lines, a missing closing quote in the middle of a file
    usually shows up instead as E100 at the next field, where the open string ends at that
    field's opening quote; E106 is reported for the last string of a file and for backslashes.

    ## Why it matters
    An unterminated string swallows the rest of the file: nothing after it can be read.

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      note "The handbook says \"stop\" at the limit line."
      fol forall x. FacesRed(x) -> must Stop(x)
    ```

    ## Fix
    Close the string with `"`; quote inside a string with single quotes:
    `note "The handbook says 'stop' at the limit line."`.
    """

    code = "E106"
    name = "unterminated-string"
