"""E110: a path given to a command cannot be used.

Emitted by `cli/main.py`, `cli/test_cmd.py`, `ir/corpus.py`, `ir/scene.py`, `syntax/source.py`; this class
documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnreadablePath(LintRule):
    """A file or folder given to a command does not exist or cannot be read.

    ## What it catches
    - a path that does not exist (`golsc-rules lint corpus/rule`);
    - a file that cannot be read (permissions), or a folder where a file is expected (a rule,
      vocabulary or scene file);
    - paths that hold no `.rules` files (nor `.vocab` files) at all.

    These diagnostics have no location. When a path given on the command line is unusable, the
    command stops with exit status 2 (a usage error); a rule file found inside a folder that
    cannot be read is reported with the other findings.

    ## Why it matters
    A command that silently skipped a missing path would report a clean corpus that was never
    checked.

    ## Example
    `golsc-rules lint corpus/rule` (for `corpus/rules`), or `golsc-rules fmt` on a folder
    with no `.rules` files in it.

    ## Fix
    Check the spelling of the path and its permissions; pass rule files, or folders that hold
    some.
    """

    code = "E110"
    name = "unreadable-path"
