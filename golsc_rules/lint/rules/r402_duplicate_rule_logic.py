"""R402: two rules have the same IR."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.lint.base import LintRule


class DuplicateRuleLogic(LintRule):
    """Two rules say exactly the same thing.

    ## What it catches
    A rule whose checked IR (variables, conditions, conclusions and exception) is identical to
    an earlier rule's, whatever their ids, titles or surface syntax (FOL or English).

    ## Why it matters
    A copy adds nothing but weight: the closure derives nothing new, the probability engine
    counts one hypothesis twice, and a later edit to one copy silently leaves the other behind.

    ## Example
    ```
    rule PD-003 "Yield to a pedestrian in the path"
      handbook "Pedestrians and crosswalks > Crosswalks"
      fol forall x, y. Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)
    rule PD-004 "Due care for pedestrians"
      handbook "Pedestrians and crosswalks > Crosswalks"
      english "If y is a pedestrian and y is in the path of x, then x must yield to y."
    ```

    ## Fix
    Remove one of them, or make the second say what it was meant to say; cite both handbook
    sections on the one that stays.
    """

    code = "R402"
    name = "duplicate-rule-logic"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        seen: dict[object, str] = {}
        for rule in corpus.rules:
            if rule.logic in seen and seen[rule.logic] != rule.id:
                yield self.make(f"rule {rule.id} states the same formula as {seen[rule.logic]}",
                                rule.span, f"remove one, or merge {rule.id} into "
                                f"{seen[rule.logic]}")
            else:
                seen.setdefault(rule.logic, rule.id)
