"""R441: the same exception disjunct, word for word, in three rules or more, where a priority or
a constraint could say it once."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic, GolscError, Severity
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.priority import defeats
from golsc_rules.ir.program import Kind, Lit, _Lowering
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.lint.base import LintRule
from golsc_rules.lint.rules.r440_dead_exception import dead_disjuncts, disjunct_text, disjuncts

Key = tuple[str, tuple[str, ...]]

MIN_RULES = 3  # [rules] sharing a disjunct before it is reported


def repeated(corpus: Corpus, at_least: int = MIN_RULES
             ) -> list[tuple[str, list[tuple[Rule, F.Formula]]]]:
    """Disjunct text -> the rules (with the disjunct) that write it, for texts in at least
    `at_least` rules, in the order of their first occurrence."""
    seen: dict[str, list[tuple[Rule, F.Formula]]] = {}
    for rule in corpus.rules:
        for d in disjuncts(rule):
            users = seen.setdefault(disjunct_text(corpus, d), [])
            if all(r.id != rule.id for r, _ in users):
                users.append((rule, d))
    return [(t, users) for t, users in seen.items() if len(users) >= at_least]


def _cases(vocab: Vocabulary, rule: Rule, f: F.Formula) -> list[list[Key]]:
    """The DNF cases of f in the rule, as scene literals without the sort literals."""
    def keep(x: Lit) -> bool:
        p = vocab.predicates.get(x.pred)
        return not x.naf and x.kind is not Kind.DERIVED and (p is None or p.sort_of is None)
    return [[(x.name, x.args) for x in conj if keep(x)]
            for conj in _Lowering(rule, vocab).dnf(f)]


def _maps(pattern: list[Key], target: list[Key], env: dict[str, str]) -> bool:
    """Some renaming of the pattern's variables sends each of its literals into target."""
    if not pattern:
        return True
    (name, args), rest = pattern[0], pattern[1:]
    for other, values in target:
        new = dict(env)
        if other == name and all(new.setdefault(a, b) == b for a, b in zip(args, values)) \
                and _maps(rest, target, new):
            return True
    return False


def hint(corpus: Corpus, users: list[tuple[Rule, F.Formula]],
         bodies: dict[str, list[list[Key]]]) -> str | None:
    """What could say the repeated disjunct once: a rule that states its case and whose
    conclusion excludes one of the users' (a priority), or a constraint that already makes it
    dead in one of them; None when neither (a handbook exception shared by several rules).
    `bodies` holds each rule's body cases (`body_cases`)."""
    vocab = corpus.vocabulary
    for rule, d in users:
        if any(dead is d for dead, _ in dead_disjuncts(vocab, rule)):
            return f"the vocabulary already rules it out in {rule.id} (R440): a constraint"
    ids = {r.id for r, _ in users}
    first, d = users[0]
    try:
        target = _cases(vocab, first, d)
    except GolscError:
        return None
    for other in corpus.rules:
        cases = bodies.get(other.id, [])
        if other.id in ids or not any(c and all(_maps(c, t, {}) for t in target)
                                      for c in cases):
            continue
        lower = [r.id for r, _ in users if defeats(other, r, vocab)]
        if lower:
            return f"rule {other.id} states the case: `priority {other.id} > " \
                f"({', '.join(lower)})`"
    return None


def body_cases(corpus: Corpus) -> dict[str, list[list[Key]]]:
    out = {}
    for rule in corpus.rules:
        try:
            out[rule.id] = _cases(corpus.vocabulary, rule, rule.logic.body)
        except GolscError:
            continue
    return out


class RepeatedException(LintRule):
    """The same exception disjunct is written in three rules or more.

    ## What it catches
    An `unless` disjunct whose text (blanks collapsed, outer parentheses dropped) is the same
    in at least three rules, when something could say it once: another rule states its case
    (the body of that rule, up to renaming and sort literals, is within the disjunct) and
    concludes what excludes one of the rules' conclusions, so a `priority` does the same; or
    the vocabulary's constraints already make it dead in one of the rules (R440). A shared
    clause with neither hint, such as a handbook exemption of emergency vehicles written in
    each rule it lifts, is not reported. It is reported once, at its first occurrence, with
    the other rules and the hint.

    ## Why it matters
    A clause pasted across rules usually states something once said elsewhere: an order
    between rules (where one rule applies, the others give way), or a scene that cannot
    happen. Pasted, it must be kept in step by hand, and a reviewer cannot tell a handbook
    exception from a priority or an impossibility.

    ## Example
    ```
    rule GT-901 ... unless MotorcycleInBlindSpot(x)
    rule GT-902 ... unless MotorcycleInBlindSpot(x)
    rule GT-903 ... unless MotorcycleInBlindSpot(x)
    ```

    ## Fix
    Where a rule states the case, declare a `priority` (`priority SH-013 > (GT-901, GT-902,
    GT-903)`); where the scene cannot happen, a `never` or `constraint` in the vocabulary
    (the disjuncts then become R440, dead); a handbook exception that is the same in each rule
    stays, with its basis in each rule's note.
    """

    code = "R441"
    name = "repeated-exception"
    severity = Severity.WARNING

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        bodies = body_cases(corpus)
        for text, users in repeated(corpus):
            why = hint(corpus, users, bodies)
            if why is None:
                continue
            (first, d), *rest = users
            others = ", ".join(r.id for r, _ in rest)
            yield self.make(f"the exception `{text}` of rule {first.id} is repeated in "
                            f"{len(rest)} other rules: {others}", d.span or first.span,
                            f"say it once: {why}")
