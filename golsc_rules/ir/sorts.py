"""Sort inference over IR formulas: each variable's sort, scoped by `exists`, joined over `|`.

Conjunctions narrow a variable to the meet of its sorts (and report sorts no entity can have
together); disjunctions widen it to the nearest common ancestor of the branches' sorts.
Negated places and exceptions are checked for compatibility but never narrow.
"""

from __future__ import annotations

from golsc_rules.errors import Diagnostic, Span, error
from golsc_rules.ir import formula as F
from golsc_rules.ir.rules import RuleLogic
from golsc_rules.ir.vocabulary import Vocabulary

Sorts = dict[str, tuple[str, Span | None]]


def join(vocab: Vocabulary, a: str, b: str) -> str | None:
    """The nearest common ancestor of two sorts, None when they share no root."""
    up = vocab.ancestors(b)
    return next((s for s in vocab.ancestors(a) if s in up), None)


class _Inference:
    def __init__(self, vocab: Vocabulary) -> None:
        self.vocab = vocab
        self.diags: list[Diagnostic] = []

    def meet(self, into: Sorts, var: str, sort: str, span: Span | None) -> None:
        seen = into.get(var)
        if seen is None:
            into[var] = (sort, span)
        elif not self.vocab.compatible(seen[0], sort):
            where = f" at {seen[1].line}:{seen[1].col}" if seen[1] else ""
            self.diags.append(error(
                "V203", f"'{var}' must be {self._a(sort)} here, but it is {self._a(seen[0])}"
                f"{where}", span, "no entity has both sorts: use another variable or another "
                "predicate"))
        else:
            into[var] = (self.vocab.meet(seen[0], sort), seen[1])

    def _a(self, sort: str) -> str:
        noun = self.vocab.sorts[sort].noun
        return ("an " if noun[:1] in "aeiou" else "a ") + noun

    def merge(self, into: Sorts, other: Sorts) -> None:
        for var, (sort, span) in other.items():
            self.meet(into, var, sort, span)

    def formula(self, f: F.Formula) -> Sorts:
        if isinstance(f, F.Modal):
            return self.formula(f.atom)
        if isinstance(f, F.Atom):
            out: Sorts = {}
            for arg, sort in zip(f.args, self.vocab.predicates[f.pred].sorts):
                self.meet(out, arg, sort, f.span)
            return out
        if isinstance(f, F.Not):
            return self.formula(f.arg)
        if isinstance(f, F.Or):
            return self.disjunction([self.formula(a) for a in f.args])
        if isinstance(f, F.Exists):
            inner = self.formula(f.body)
            inner.pop(f.var, None)
            return inner
        out = {}
        for a in F.children(f):
            self.merge(out, self.formula(a))
        return out

    def disjunction(self, branches: list[Sorts]) -> Sorts:
        out: Sorts = {}
        for var in dict.fromkeys(v for b in branches for v in b):
            sorts = [b[var] for b in branches if var in b]
            if len(sorts) < len(branches):
                continue  # a branch that does not mention var does not narrow it (FD-002)
            sort: str | None = sorts[0][0]
            for s, _ in sorts[1:]:
                sort = join(self.vocab, sort, s) if sort else None
            if sort is not None:
                out[var] = (sort, sorts[0][1])
        return out

    def check_only(self, narrowed: Sorts, f: F.Formula) -> None:
        """Each atom of an exception must fit the rule's sorts, without narrowing them."""
        stack: list[tuple[F.Formula, frozenset[str]]] = [(f, frozenset())]
        while stack:
            node, bound = stack.pop()
            if isinstance(node, F.Atom):
                for arg, sort in zip(node.args, self.vocab.predicates[node.pred].sorts):
                    if arg not in bound:
                        self.meet(dict(narrowed), arg, sort, node.span)
            elif isinstance(node, F.Exists):
                self.formula(node)  # the bound variable's own sorts must agree
                stack.append((node.body, bound | {node.var}))
            else:
                stack.extend((c, bound) for c in F.children(node))


def infer_sorts(logic: RuleLogic, vocab: Vocabulary) -> tuple[Sorts, list[Diagnostic]]:
    """Each universal variable's sort, and V203 for a variable with incompatible sorts."""
    inf = _Inference(vocab)
    sorts = _positive(inf, logic.body)
    for h in logic.heads:
        inf.merge(sorts, inf.formula(h))
    for neg in _negated(logic.body):
        inf.check_only(sorts, neg)
    if logic.unless is not None:
        inf.check_only(sorts, logic.unless)
    return sorts, inf.diags


def _positive(inf: _Inference, f: F.Formula) -> Sorts:
    """Sorts from the non-negated parts of a body (a negated atom never narrows)."""
    if isinstance(f, F.Not):
        return {}
    if isinstance(f, F.Or):
        return inf.disjunction([_positive(inf, a) for a in f.args])
    if isinstance(f, F.Exists):
        inner = _positive(inf, f.body)
        inner.pop(f.var, None)
        return inner
    if isinstance(f, (F.And, F.Implies, F.Iff)):
        out: Sorts = {}
        for a in F.children(f):
            inf.merge(out, _positive(inf, a))
        return out
    return inf.formula(f)


def _negated(f: F.Formula) -> list[F.Formula]:
    return [n for n in F.walk(f) if isinstance(n, F.Not)]
