"""R422: a priority orders rules whose conclusions can never exclude each other."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic, Severity
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.priority import can_defeat
from golsc_rules.lint.base import LintRule


class PriorityWithoutEffect(LintRule):
    """A rule of a `priority` declaration has no conclusion that can exclude one of the others'.

    ## What it catches
    A rule in `priority A > B > (C, D)` none of whose conclusions is exclusive with a
    conclusion of a rule that the same declaration orders it with, for any road users: no
    `exclusive` declaration of the vocabulary over conclusions relates them, nor the built-in
    `must A` / `must not A` and `may A` / `must not A`. When no two rules of the declaration can meet, the warning is on
    the declaration.

    ## Why it matters
    A priority only defeats a lower rule's conclusion that excludes a higher rule's conclusion
    (docs/semantics.md); between rules that conclude unrelated duties it does nothing, which
    usually means that the rules are not the ones meant, or that the `exclusive` declaration
    the order relies on is missing.

    ## Example
    ```
    rule GT-101 "Stop when stopped"
      handbook "Right-of-way and intersections > Stopping"
      fol forall x. Stopped(x) -> must Stop(x)

    rule GT-102 "Scan when approaching"
      handbook "Right-of-way and intersections > Scanning"
      fol forall x. Stopped(x) -> must Scan(x)

    priority GT-101 > GT-102
    ```

    ## Fix
    Order the rules whose conclusions exclude each other, or declare the exclusion in the
    vocabulary (`exclusive must Stop(x), must Proceed(x)`); remove a priority that orders
    nothing.
    """

    code = "R422"
    name = "priority-without-effect"
    severity = Severity.WARNING

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        vocab = corpus.vocabulary
        for decl in corpus.priorities.declarations:
            rules = {r: corpus.rule(r) for r in decl.chain}
            if any(r is None for r in rules.values()) or len(decl.groups) < 2:
                continue
            meets = {rid: [o for o in decl.ordered_with(rid)
                           if can_defeat(rules[rid], rules[o], vocab)]  # type: ignore[arg-type]
                     for rid in decl.chain}
            if not any(meets.values()):
                yield self.make(f"`{decl}` does nothing: no conclusion of one of its rules can "
                                "exclude a conclusion of another", decl.span,
                                "order rules whose conclusions exclude each other (an "
                                "`exclusive` declaration, or must A / must not A)")
                continue
            for rid in decl.chain:
                if not meets[rid]:
                    yield self.make(f"{rid} in `{decl}` does nothing: none of its conclusions "
                                    "can exclude a conclusion of the rules it is ordered with",
                                    decl.spans.get(rid) or decl.span,
                                    "remove it from the declaration, or order it with the "
                                    "rules it can defeat or be defeated by")
