"""R440: an `unless` disjunct that cannot hold together with the rule's body (plain lint, no Z3).

Also the helpers R441 shares: a rule's top-level exception disjuncts and their text.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Iterator

from golsc_rules.errors import Diagnostic, GolscError, Severity
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Kind, Lit, _Lowering
from golsc_rules.ir.rounds import exclusive_pairs
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.scene import constraint_violations, sort_facts
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.lint.base import LintRule


def disjuncts(rule: Rule) -> list[F.Formula]:
    """The top-level disjuncts of the rule's `unless` part, as written."""
    def tops(f: F.Formula) -> list[F.Formula]:
        return [x for a in f.args for x in tops(a)] if isinstance(f, F.Or) else [f]
    return tops(rule.logic.unless) if rule.logic.unless is not None else []


def disjunct_text(corpus: Corpus, f: F.Formula) -> str:
    """The disjunct's source text with blanks collapsed and outer parentheses dropped."""
    src = corpus.source(f.span.path) if f.span is not None else None
    text = src.text[f.span.start:f.span.end] if src is not None and f.span else repr(f)
    text = re.sub(r"\s+", " ", text).strip()
    while text.startswith("(") and text.endswith(")") and _balanced(text[1:-1]):
        text = text[1:-1].strip()
    return text


def _balanced(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += {"(": 1, ")": -1}.get(ch, 0)
        if depth < 0:
            return False
    return depth == 0


def impossible(vocab: Vocabulary, sorts: dict[str, str], lits: Iterable[Lit]) -> str | None:
    """Why the scene literals cannot be reported together (a literal and its negation, an
    observable `exclusive` pair, a `never` constraint, two disjoint sorts), or None."""
    facts = list(sort_facts(vocab, sorts))
    for x in lits:
        if x.kind is not Kind.DERIVED and not x.naf:
            facts.append(GroundLiteral(F.Atom(x.pred, x.args), x.kind is Kind.REPORTED_FALSE))
    pos = {f.atom for f in facts if not f.negated}
    clash = next((f for f in facts if f.negated and f.atom in pos), None)
    if clash is not None:
        return f"{clash.atom.pred}({', '.join(clash.atom.args)}) and its negation"
    pair = next(iter(exclusive_pairs(vocab, pos)), None)
    if pair is not None:
        return f"`exclusive {pair[2].left.pred}, {pair[2].right.pred}` (declared at {pair[2].span})"
    found = constraint_violations(vocab, facts)
    if found:
        c = found[0][0]
        return f"`{c}` (declared at {c.span})"
    return _sort_clash(vocab, facts)


def _sort_clash(vocab: Vocabulary, facts: list[GroundLiteral]) -> str | None:
    own: dict[str, list[str]] = {}
    for f in facts:
        p = vocab.predicates.get(f.atom.pred)
        if p is not None and p.sort_of is not None and not f.negated:
            own.setdefault(f.atom.args[0], []).append(p.sort_of)
    for var, sorts in own.items():
        for a in sorts:
            for b in sorts:
                if not vocab.compatible(a, b):
                    return f"{var} cannot be both {a} and {b} (disjoint sorts)"
    return None


def dead_disjuncts(vocab: Vocabulary, rule: Rule) -> Iterator[tuple[F.Formula, str]]:
    """Each exception disjunct that no case of the body can hold with, and why (the first
    case's reason)."""
    try:
        low = _Lowering(rule, vocab)
        body = low.dnf(rule.logic.body)
        cases = [(d, [low.dnf(d)]) for d in disjuncts(rule)]
    except GolscError:  # a rule the lowering rejects has its own diagnostic
        return
    sorts = dict(rule.sorts)
    for d, (parts,) in cases:
        reasons = [impossible(vocab, sorts, (*b, *p)) for b in body for p in parts]
        if reasons and all(reasons):
            yield d, reasons[0]  # type: ignore[misc]


class DeadException(LintRule):
    """An exception disjunct cannot hold together with the rule's body.

    ## What it catches
    A disjunct of `unless` that no scene satisfying the rule's body can satisfy: with every case
    of the body, its literals contain a literal and its negation, two sorts declared
    `disjoint`, an observable `exclusive` pair or an instance of a `never` / `constraint`
    declaration of the vocabulary. The check is syntactic (no Z3; it runs in plain `lint`):
    it looks for the forbidden literals themselves among those of the body and the disjunct,
    with the variables as written (an `exists` variable is matched like any other).

    ## Why it matters
    The exception never applies, so it only makes the rule harder to read and to audit. It
    usually describes a scene that cannot happen, which the vocabulary already rules out
    (often after a constraint was added for it).

    ## Example
    ```
    never FacesDarkSignal(x) & CrossTraffic(y, x) & FacesRed(y)   # in a .vocab file

    rule TS-900 "Proceed with care at a dark signal"
      handbook "Traffic signals > Dark signal"
      fol forall x, y. FacesDarkSignal(x) & CrossTraffic(y, x) -> must Yield(x, y)
            unless FacesRed(y)
    ```

    ## Fix
    Remove the disjunct; if the scene it describes can happen, the constraint is wrong.
    """

    code = "R440"
    name = "dead-exception"
    severity = Severity.WARNING

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        for rule in corpus.rules:
            for d, why in dead_disjuncts(corpus.vocabulary, rule):
                text = disjunct_text(corpus, d)
                yield self.make(f"rule {rule.id}: the exception `{text}` cannot hold together "
                                f"with the rule's body: {why}", d.span or rule.span,
                                "remove the disjunct: the vocabulary rules the scene out")
