"""V206: a declared predicate that no rule uses."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic, Severity
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.formula import atoms
from golsc_rules.lint.base import LintRule


class PredicateNeverUsed(LintRule):
    """An observable predicate is declared but no rule mentions it.

    ## What it catches
    An `observable` declaration (sort predicates excluded) that no rule of the corpus uses in
    a condition or an exception.

    ## Why it matters
    Perception may still report it, but it can never change a conclusion: the evidence
    selector will never send it and the probability engine gives it no weight. Usually it
    means a rule was forgotten or written with another predicate.

    Not checked when the rules bring no vocabulary of their own and are read against the
    bundled one: a single file of new rules is not expected to use the whole vocabulary.

    ## Example
    ```
    observable Tailgated(vehicle)
      reads "{1} is tailgated"
      means "a following vehicle is closer than the safe headway"
    ```
    with no rule that mentions `Tailgated`.

    ## Fix
    Use it in the rule it was declared for, or remove it.
    """

    code = "V206"
    name = "predicate-never-used"
    severity = Severity.WARNING

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        if not corpus.rules or corpus.borrowed_vocabulary:
            return
        used: set[str] = set()
        for r in corpus.rules:
            used.update(a.pred for a in atoms(r.logic.body))
            if r.logic.unless is not None:
                used.update(a.pred for a in atoms(r.logic.unless))
        for p in corpus.vocabulary.predicates.values():
            if p.kind == "observable" and p.sort_of is None and p.name not in used:
                yield self.make(f"observable '{p.name}' is declared but no rule uses it", p.span,
                                "use it in a rule, or remove the declaration")
