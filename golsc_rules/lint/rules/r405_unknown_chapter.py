"""R405: a citation names a handbook chapter that does not exist."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.lint.base import LintRule


class UnknownChapter(LintRule):
    """A handbook citation starts with a chapter name that is not in the chapter list.

    ## What it catches
    A `handbook "Chapter > topic"` whose chapter is not one of the lines of
    `corpus/handbook-chapters.txt` (the chapters of the handbook digest).

    ## Why it matters
    `golsc-rules list --section` and the reports group rules by chapter; a misspelt chapter
    hides a rule from its section and breaks the link to the handbook.

    ## Example
    ```
      handbook "Right of way > Uncontrolled intersection"
    ```

    ## Fix
    Use the chapter's exact name: `"Right-of-way and intersections > Uncontrolled intersection"`.
    """

    code = "R405"
    name = "unknown-chapter"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        for a, _ in corpus.ast_rules:
            for h in a.handbook[:1]:
                chapter = h.value.split(" > ")[0].strip()
                if chapter and chapter not in corpus.chapters:
                    near = difflib.get_close_matches(chapter, list(corpus.chapters), n=1,
                                                     cutoff=0.4)
                    yield self.make(f"unknown handbook chapter {chapter!r}", h.span,
                                    f"did you mean {near[0]!r}?" if near else
                                    "use a chapter from corpus/handbook-chapters.txt")
