"""R401: two rules share an id."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.lint.base import LintRule


class DuplicateRuleId(LintRule):
    """Two rules in the corpus have the same id.

    ## What it catches
    A `rule ID` that an earlier rule (in any file of the corpus) already uses.

    ## Why it matters
    Ids are how proofs, test cases, unsat cores and reports name a rule; an id that names two
    rules makes every one of them ambiguous.

    ## Example
    ```
    rule RW-008 "Yield to a road user already in the intersection"
      ...
    rule RW-008 "Yield at a T intersection"
    ```

    ## Fix
    Give the second rule its own id, e.g. `RW-011`, or a letter suffix `RW-008b` when it
    splits the same handbook line.
    """

    code = "R401"
    name = "duplicate-rule-id"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        seen: dict[str, object] = {}
        for a, _ in corpus.ast_rules:
            if a.rule_id in seen:
                yield self.make(f"rule id {a.rule_id} is already used at {seen[a.rule_id]}",
                                a.id_span, "give this rule another id (e.g. a letter suffix)")
            else:
                seen[a.rule_id] = a.id_span
