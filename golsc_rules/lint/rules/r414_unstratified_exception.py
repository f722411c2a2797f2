"""R414: exceptions that are not stratified (a conclusion depends on its own absence)."""

from __future__ import annotations

from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.rules import Rule
from golsc_rules.lint.base import LintRule


def _modal_names(f: F.Formula | None) -> set[str]:
    return {n.name for n in F.walk(f) if isinstance(n, F.Modal)} if f is not None else set()


def dependency_edges(rules: tuple[Rule, ...]) -> list[tuple[str, str, bool, Rule]]:
    """(premise, conclusion, through-an-exception, rule) for every modal premise of every rule."""
    edges: list[tuple[str, str, bool, Rule]] = []
    for r in rules:
        heads = {h.name for h in r.logic.heads}
        for head in sorted(heads):
            edges.extend((p, head, False, r) for p in sorted(_modal_names(r.logic.body)))
            edges.extend((p, head, True, r) for p in sorted(_modal_names(r.logic.unless)))
    return edges


def components(nodes: set[str], edges: list[tuple[str, str, bool, Rule]]) -> dict[str, int]:
    """Strongly connected components (Kosaraju, iterative): node -> component number."""
    succ: dict[str, list[str]] = {n: [] for n in nodes}
    pred: dict[str, list[str]] = {n: [] for n in nodes}
    for a, b, _, _ in edges:
        succ[a].append(b)
        pred[b].append(a)
    order, seen = [], set()
    for start in sorted(nodes):
        if start in seen:
            continue
        stack = [(start, iter(succ[start]))]
        seen.add(start)
        while stack:
            node, it = stack[-1]
            nxt = next((n for n in it if n not in seen), None)
            if nxt is None:
                order.append(node)
                stack.pop()
            else:
                seen.add(nxt)
                stack.append((nxt, iter(succ[nxt])))
    comp: dict[str, int] = {}
    for i, start in enumerate(reversed(order)):
        if start in comp:
            continue
        todo = [start]
        comp[start] = i
        while todo:
            for p in pred[todo.pop()]:
                if p not in comp:
                    comp[p] = i
                    todo.append(p)
    return comp


class UnstratifiedException(LintRule):
    """A conclusion depends, through an `unless`, on itself.

    ## What it catches
    A cycle in the dependency graph of the corpus's conclusions that passes through an
    exception: rule A concludes `must Yield(x, y)` unless `must Proceed(x)` holds, while rule B
    concludes `must Proceed(x)` from `must Yield(x, y)` (directly or through other rules).

    ## Why it matters
    Exceptions are negation as failure, evaluated stratum by stratum: a conclusion is settled
    before any rule asks whether it is absent. A cycle through an exception has no such order,
    so whether the conclusion holds depends on the order of evaluation (or has no stable answer
    at all), and the closure, Z3 and clingo could disagree.

    ## Example
    ```
    rule XX-001 "yield unless proceeding"
      handbook "Right-of-way and intersections > example"
      fol forall x, y. PathsCross(x, y) -> must Yield(x, y) unless must Proceed(x)
    rule XX-002 "proceed when yielding"
      handbook "Right-of-way and intersections > example"
      fol forall x, y. must Yield(x, y) -> must Proceed(x)
    ```

    ## Fix
    State the exception with the observable condition that makes the other rule fire, not
    with its conclusion, or break the chain of conclusions.
    """

    code = "R414"
    name = "unstratified-exception"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        edges = dependency_edges(corpus.rules)
        nodes = {a for a, _, _, _ in edges} | {b for _, b, _, _ in edges}
        comp = components(nodes, edges)
        reported: set[str] = set()
        for a, b, negative, rule in edges:
            if negative and comp[a] == comp[b] and rule.id not in reported:
                reported.add(rule.id)
                span = rule.logic.unless.span if rule.logic.unless is not None else rule.span
                yield self.make(f"rule {rule.id} concludes {b} unless {a}, but {a} depends on "
                                f"{b}: the exception is not stratified", span,
                                "write the exception with observable conditions instead")
