"""V205: an action predicate that no rule concludes."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.lint.base import LintRule


class ActionNeverConcluded(LintRule):
    """An action (derived predicate) is declared, but no rule concludes it.

    ## What it catches
    An `action` of the vocabulary that appears in no rule's conclusion. It may still appear in
    a condition (`must Yield(x, y) & ...`), where it can then never hold.

    ## Why it matters
    Derived predicates get their truth only from rules: one that nothing concludes is dead
    weight at best, and at worst makes a condition that mentions it silently unsatisfiable.

    Not checked when the rules bring no vocabulary of their own and are read against the
    bundled one: a single file of new rules is not expected to use the whole vocabulary.

    ## Example
    ```
    action PullOver(vehicle)
      reads "{1} pull over"
      means "..."
    ```
    with no rule ending in `must PullOver(x)`.

    ## Fix
    Write the rule that concludes it, or remove the declaration.
    """

    code = "V205"
    name = "action-never-concluded"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        if not corpus.rules or corpus.borrowed_vocabulary:
            return
        concluded = {h.atom.pred for r in corpus.rules for h in r.logic.heads}
        for p in corpus.vocabulary.predicates.values():
            if p.kind == "action" and p.name not in concluded:
                yield self.make(f"action '{p.name}' is declared but no rule concludes it", p.span,
                                "add a rule whose conclusion is this action, or remove it")
