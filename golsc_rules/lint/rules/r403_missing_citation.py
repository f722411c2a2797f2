"""R403: a rule has no handbook citation."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.lint.base import LintRule


class MissingCitation(LintRule):
    """A rule does not cite the handbook section it comes from.

    ## What it catches
    A `rule` block without a `handbook "Chapter > topic"` line, with an empty one, or with
    more than one.

    ## Why it matters
    Every rule of the corpus must be traceable to the California Driver Handbook: a reviewer
    checks the formula against the text it cites, and a report can say which section a
    warning rests on.

    ## Example
    ```
    rule RW-008 "Yield to a road user already in the intersection"
      fol forall x, y. ... -> must Yield(x, y)
    ```

    ## Fix
    Add `handbook "Right-of-way and intersections > Uncontrolled intersection"` (a chapter
    from `corpus/handbook-chapters.txt`, then ` > ` and the topic).
    """

    code = "R403"
    name = "missing-citation"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        for a, _ in corpus.ast_rules:
            if not a.handbook:
                yield self.make(f"rule {a.rule_id} does not cite a handbook section", a.id_span,
                                'add `handbook "Chapter > topic"` under the rule line')
            elif len(a.handbook) > 1:
                yield self.make(f"rule {a.rule_id} has {len(a.handbook)} handbook citations",
                                a.handbook[1].span, "keep one; mention the others in a `note`")
            elif not a.handbook[0].value.strip():
                yield self.make("the handbook citation is empty", a.handbook[0].span,
                                'write "Chapter > topic"')
