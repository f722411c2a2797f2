"""E105: a file is larger than the size limit.

Emitted by `syntax/source.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class FileTooLarge(LintRule):
    """A file is larger than the 2 MiB limit.

    ## What it catches
    A rule or vocabulary file larger than 2,097,152 bytes (2 MiB; the message rounds the limit
    to 2.1 MB). The file is refused before it is parsed.

    ## Why it matters
    The whole bundled corpus is a small fraction of that size; a file this large is almost
    certainly not a rule file (a log, a data dump, a generated file gone wrong), and parsing it
    would cost time and memory for nothing.

    ## Example
    A 3 MB scene log saved by mistake as `corpus/rules/replay.rules`.

    ## Fix
    Split the rules over several files in the same folder (a folder is read whole), or move the
    file that is not a rule file out of the corpus.
    """

    code = "E105"
    name = "file-too-large"
