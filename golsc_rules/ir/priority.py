"""The priority relation between rules (`priority A > B > C`): declarations, their checks, and
which conclusions of a higher rule defeat which conclusions of a lower one (docs/semantics.md).

A declaration orders each rule before every rule after it; the relation is the transitive
closure of every declaration of the corpus and must be acyclic (R421). Where a higher rule
fires, a conclusion of a lower rule that is exclusive with one of the higher rule's conclusions
(a declared `exclusive` over conclusions, or the built-in must A / must not A and may A / must
not A), for the same road users, is defeated. `defeats` says, for one ordered pair of rules,
which heads meet which, and how the higher rule's variables map to the lower rule's.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from functools import cached_property

from golsc_rules.errors import Diagnostic, Span, error
from golsc_rules.ir.formula import Modal, Modality
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.vocabulary import Pattern, Vocabulary
from golsc_rules.syntax import ast

BUILTIN_EXCLUSIONS = ((Modality.MUST, Modality.MUST_NOT), (Modality.MAY, Modality.MUST_NOT))


@dataclass(frozen=True)
class Priority:
    """One declaration: its groups of rule ids, highest first (the rules of a group are not
    ordered between themselves), with where each id was written."""

    groups: tuple[tuple[str, ...], ...]
    spans: dict[str, Span | None] = field(default_factory=dict, compare=False, hash=False)
    span: Span | None = field(default=None, compare=False)
    note: str | None = None

    @property
    def chain(self) -> tuple[str, ...]:
        """Every rule id of the declaration, in the order written."""
        return tuple(r for g in self.groups for r in g)

    def ordered_with(self, rule_id: str) -> tuple[str, ...]:
        """The rules of the declaration above or below the rule (not those of its group)."""
        return tuple(r for g in self.groups if rule_id not in g for r in g)

    def __str__(self) -> str:
        return "priority " + " > ".join(g[0] if len(g) == 1 else f"({', '.join(g)})"
                                        for g in self.groups)


@dataclass(frozen=True)
class Priorities:
    """Every declaration of a corpus; `pairs` is the relation (higher, lower), transitive."""

    declarations: tuple[Priority, ...] = ()

    @cached_property
    def pairs(self) -> frozenset[tuple[str, str]]:
        return closure(direct_edges(self.declarations))

    def __bool__(self) -> bool:
        return bool(self.declarations)

    def higher(self, a: str, b: str) -> bool:
        """Whether rule a takes precedence over rule b."""
        return (a, b) in self.pairs


def direct_edges(decls: Iterable[Priority]) -> list[tuple[str, str]]:
    """(higher, lower) for each rule and each rule of a later group of its declaration."""
    out: dict[tuple[str, str], None] = {}
    for d in decls:
        for i, group in enumerate(d.groups):
            later = [b for g in d.groups[i + 1:] for b in g]
            out.update(((a, b), None) for a in group for b in later if a != b)
    return list(out)


def closure(edges: Iterable[tuple[str, str]]) -> frozenset[tuple[str, str]]:
    """The transitive closure of the edges, without a rule over itself (a cycle, R421)."""
    succ: dict[str, set[str]] = {}
    for a, b in edges:
        succ.setdefault(a, set()).add(b)
    out: set[tuple[str, str]] = set()
    for start in succ:
        seen: set[str] = set()
        todo = list(succ[start])
        while todo:
            n = todo.pop()
            if n not in seen:
                seen.add(n)
                todo.extend(succ.get(n, ()))
        out.update((start, n) for n in seen if n != start)
    return frozenset(out)


# ---- building and checking declarations -------------------------------------------------------
def build_priorities(decls: Iterable[ast.APriority], rule_ids: Iterable[str]
                     ) -> tuple[Priorities, list[Diagnostic]]:
    """The IR of the declarations; R420 for an id no rule has, R421 for a cycle. Unknown ids
    are left out of the relation, and so is the declaration that closes a cycle."""
    known = list(dict.fromkeys(rule_ids))
    known_set = set(known)
    diags: list[Diagnostic] = []
    kept: list[Priority] = []
    for a in decls:
        diags.extend(_unknown(rid, span, known) for g in a.chain for rid, span in g
                     if rid not in known_set)
        groups = tuple(t for t in (tuple(r for r, _ in g if r in known_set) for g in a.chain)
                       if t)
        spans: dict[str, Span | None] = {r: s for g in a.chain for r, s in g}
        decl = Priority(groups, spans, a.span, a.note.value if a.note is not None else None)
        cycle = find_cycle(direct_edges([*kept, decl]))
        if cycle is not None:
            diags.append(_cycle(decl, cycle))
            continue
        kept.append(decl)
    return Priorities(tuple(kept)), diags


def _unknown(rid: str, span: Span, known: list[str]) -> Diagnostic:
    near = difflib.get_close_matches(rid, known, n=1, cutoff=0.6)
    return error("R420", f"priority names rule {rid}, which the corpus does not have", span,
                 f"did you mean {near[0]}?" if near else
                 "a priority orders rules of the corpus by their ids (`golsc-rules list`)")


def _cycle(decl: Priority, cycle: list[str]) -> Diagnostic:
    at = next((decl.spans.get(r) for r in cycle if r in decl.spans), decl.span)
    return error("R421", f"the priorities are cyclic: {' > '.join([*cycle, cycle[0]])}",
                 at or decl.span,
                 "a priority is a strict order: remove or reverse one of these declarations")


def find_cycle(edges: list[tuple[str, str]]) -> list[str] | None:
    """A cycle of the graph as its nodes in order (None when it is acyclic), found from the
    first node, in sorted order, that lies on one."""
    succ: dict[str, list[str]] = {}
    for a, b in edges:
        succ.setdefault(a, []).append(b)
    state: dict[str, int] = {}  # 1: on the path, 2: done
    for root in sorted(succ):
        if root in state:
            continue
        path: list[str] = [root]
        its = [iter(sorted(succ.get(root, ())))]
        state[root] = 1
        while its:
            nxt = next(its[-1], None)
            if nxt is None:
                state[path.pop()] = 2
                its.pop()
            elif state.get(nxt) == 1:
                return path[path.index(nxt):]
            elif nxt not in state:
                state[nxt] = 1
                path.append(nxt)
                its.append(iter(sorted(succ.get(nxt, ()))))
    return None


# ---- which conclusions defeat which ------------------------------------------------------------
def exclusive_patterns(vocab: Vocabulary | None) -> list[tuple[Pattern, Pattern]]:
    """The conclusion exclusions: declared ones over modal atoms, then must A / must not A and
    may A / must not A for each action A of the vocabulary (the conflict check's list)."""
    if vocab is None:
        return []
    out = [(e.left, e.right) for e in vocab.exclusions
           if e.left.modality is not None and e.right.modality is not None]
    for p in vocab.predicates.values():
        if p.kind != "action":
            continue
        args = ("x", "y")[:p.arity]
        out.extend((Pattern(a, p.name, args), Pattern(b, p.name, args))
                   for a, b in BUILTIN_EXCLUSIONS)
    return out


@dataclass(frozen=True)
class Defeat:
    """The higher rule's head `high` excludes the lower rule's head `low`: where the higher rule
    fires with `mapping` (its variables -> the lower head's variables, or fresh names), the
    lower rule does not conclude `low`."""

    higher: str
    lower: str
    high: Modal
    low: Modal
    mapping: tuple[tuple[str, str], ...]


def defeats(high_rule: Rule, low_rule: Rule, vocab: Vocabulary | None) -> list[Defeat]:
    """Every way a conclusion of the higher rule excludes one of the lower rule's, once each."""
    out: dict[tuple[object, ...], Defeat] = {}
    pats = exclusive_patterns(vocab)
    for h in high_rule.logic.heads:
        for low in low_rule.logic.heads:
            for p, q in [*pats, *((q, p) for p, q in pats)]:
                mapping = _unify(h, p, low, q, high_rule.logic.variables)
                if mapping is not None:
                    d = Defeat(high_rule.id, low_rule.id, h, low, mapping)
                    out.setdefault((h, low, mapping), d)
    return list(out.values())


def _matches(m: Modal, p: Pattern) -> bool:
    return m.modality is p.modality and m.atom.pred == p.pred and len(p.args) == len(m.atom.args)


def _unify(h: Modal, p: Pattern, low: Modal, q: Pattern, high_vars: tuple[str, ...]
           ) -> tuple[tuple[str, str], ...] | None:
    """The higher rule's variables in terms of the lower head's variables when h matches p and
    low matches q on one instance of the constraint; None when they cannot, or when the
    constraint would need two variables of the lower head to be equal (not expressed)."""
    if not (_matches(h, p) and _matches(low, q)):
        return None
    parent: dict[tuple[str, str], tuple[str, str]] = {}

    def find(n: tuple[str, str]) -> tuple[str, str]:
        while parent.get(n, n) != n:
            n = parent[n]
        return n

    def union(a: tuple[str, str], b: tuple[str, str]) -> None:
        parent[find(a)] = find(b)

    for v, pv in zip(h.atom.args, p.args):
        union(("h", v), ("p", pv))
    for v, qv in zip(low.atom.args, q.args):
        union(("l", v), ("p", qv))
    lows: dict[tuple[str, str], str] = {}
    for v in low.atom.args:
        root = find(("l", v))
        if lows.setdefault(root, v) != v:
            return None
    taken = set(low.atom.args)
    mapping: list[tuple[str, str]] = []
    for v in high_vars:
        root = find(("h", v))
        if root in lows:
            mapping.append((v, lows[root]))
            continue
        name = _fresh(v, taken)
        lows[root] = name
        mapping.append((v, name))
    return tuple(mapping)


def _fresh(name: str, taken: set[str]) -> str:
    candidate, k = name, 0
    while candidate in taken:
        k += 1
        candidate = f"{name}_{k}"
    taken.add(candidate)
    return candidate


def can_defeat(high_rule: Rule, low_rule: Rule, vocab: Vocabulary | None) -> bool:
    """Whether some conclusion of one rule can exclude one of the other's (either way)."""
    return bool(defeats(high_rule, low_rule, vocab) or defeats(low_rule, high_rule, vocab))


def ordered_pairs(priorities: Priorities, rule_ids: Iterable[str]) -> Iterator[tuple[str, str]]:
    """The relation's pairs among these rules, sorted."""
    present = set(rule_ids)
    yield from sorted((a, b) for a, b in priorities.pairs if a in present and b in present)
