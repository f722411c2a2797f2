"""Z502 conflicts: two rules whose conclusions exclude each other (a declared `exclusive` over
conclusions, or the built-in must A / must not A and may A / must not A) and that one valid
scene triggers together, decided with the closure's reading (bounded grounding with Clark
completion and exceptions), each conflict shown by a minimal witness scene."""

from __future__ import annotations

import dataclasses
import itertools
import re
import time
from dataclasses import dataclass

import z3

from golsc_rules.ir.vocabulary import Pattern, Vocabulary
from golsc_rules.logic.context import Context
from golsc_rules.logic.ground import Grounding, Key, all_of, any_of
from golsc_rules.logic.report import (
    CODES,
    CheckResult,
    Finding,
    Resolution,
    Witness,
    timeout_finding,
)
from golsc_rules.logic.solver import Answer, assume, check, cover
from golsc_rules.logic.theory import Constraint, conclusion_exclusions, derived_heads, empty_sorts
from golsc_rules.logic.verdict import SZS, Verdict


@dataclass(frozen=True)
class Pair:
    """Rule `left` concludes the constraint's left pattern, rule `right` its right one."""

    constraint: Constraint
    left: str
    right: str

    @property
    def name(self) -> str:
        return f"{self.left} / {self.right}: {self.constraint}"


def conflicts(ctx: Context) -> CheckResult:
    """Every candidate pair, decided on scenes of up to k entities; the pairs that a priority
    orders and that fire together once the priorities' defeats are ignored are reported apart,
    as resolved (the defeats make them never conflict). With a verdict cache, only the pairs
    whose dependency cone changed are decided, over the union of their cones."""
    start = time.perf_counter()
    pairs = candidate_pairs(ctx)
    keys = {p.name: ctx.cones.key("conflicts", (p.left, p.right), p.name) for p in pairs}
    outcome: dict[str, tuple[object, ...]] = {}
    if ctx.cache is not None:
        for p in pairs:
            if (hit := ctx.cache.get(keys[p.name])) is not None:
                outcome[p.name] = hit
    todo = [p for p in pairs if p.name not in outcome]
    extra: list[Finding] = []
    if todo:
        ctx.say(f"conflicts: deciding {len(todo)} of {len(pairs)} pairs")
        whole = len(todo) == len(pairs)
        sub = ctx if whole else ctx.restricted(ctx.cones.of(r for p in todo
                                                             for r in (p.left, p.right)))
        decided, extra = _decide(sub, todo, whole)
        if ctx.cache is not None:
            ctx.cache.stats.count("conflicts", [p.name for p in todo])
            for name, value in decided.items():
                if not extra:  # an unexplained violation: decide every pair again next time
                    ctx.cache.put(keys[name], value, _known(value))
        outcome.update(decided)
    names = sorted(outcome)
    findings = [_located(ctx, outcome[n][1]) for n in names if outcome[n][0] == "met"]
    unknowns = [_located(ctx, outcome[n][1]) for n in names
                if outcome[n][0] == "unknown"] + extra
    resolved = [r for n in names if isinstance(r := outcome[n][2], Resolution)]
    met = len(findings)
    apart = len(pairs) - met - len(unknowns) + len(extra) - len(resolved)
    return CheckResult("conflicts", len(pairs), tuple(findings), tuple(unknowns),
                       time.perf_counter() - start, _encoding(ctx),
                       (_note(len(pairs), apart, len(resolved), ctx),), tuple(resolved))


def _located(ctx: Context, f: object) -> Finding:
    """A finding from the cache gets the spans of the rules as they are now."""
    assert isinstance(f, Finding)
    return dataclasses.replace(f, spans=ctx.spans(f.rules))


def _decide(ctx: Context, pairs: list[Pair], whole: bool
            ) -> tuple[dict[str, tuple[object, ...]], list[Finding]]:
    """(kind, finding, resolution) of each pair, kind "met", "never" or "unknown"; and the
    unexplained-violation unknown (only when every pair of the corpus is asked)."""
    g = ctx.ground
    goals = _Goals(g)
    resolved = {f"{r.higher}|{r.lower}|{r.constraint}": r for r in _resolved(ctx, goals, pairs)}
    used = conclusion_exclusions(ctx.vocab, derived_heads(ctx.program))
    first = check(g.solver, [assume(g.solver, goals.violated(used))]) if pairs else None
    formulas = {p.name: goals.pair(p) for p in pairs}
    if first is not None and first.result == "unsat":
        met: dict[str, Answer] = {}  # one check settles every pair
        unknown: dict[str, Answer] = {}
    else:
        met, _never, unknown = cover(g.solver, formulas)
    out: dict[str, tuple[object, ...]] = {}
    for p in pairs:
        res = resolved.get(f"{p.left}|{p.right}|{p.constraint}") or \
            resolved.get(f"{p.right}|{p.left}|{p.constraint}")
        if p.name in met:
            out[p.name] = ("met", _strip(_witnessed(ctx, goals, p, formulas[p.name])), res)
        elif p.name in unknown:
            out[p.name] = ("unknown", _strip(timeout_finding(
                "conflicts", f"rules {p.left} and {p.right}",
                unknown[p.name].satisfiability(ctx.options.bound), (p.left, p.right), ())), res)
        else:
            out[p.name] = ("never", None, res)
    extra = []
    if whole and first is not None and first.result == "sat" and not met and not unknown:
        extra.append(_unexplained(ctx, first.seconds))  # never read as passed
    return out, extra


def _witnessed(ctx: Context, goals: _Goals, p: Pair, goal: z3.BoolRef) -> Finding:
    """The pair's finding, its witness searched over the pair's own dependency cone: a smaller
    grounding, and a witness that depends on the pair's rules only, so that the same pair gives
    the same witness in any corpus (with the verdict cache or without it)."""
    cone = ctx.cones.of((p.left, p.right))
    if len(cone) == len(ctx.rules):
        return _finding(ctx, goals, p, goal)
    own = ctx.restricted(cone)
    mine = _Goals(own.ground)
    return _finding(own, mine, p, mine.pair(p))


def _known(value: tuple[object, ...]) -> bool:
    """Not an unknown (a Z506 of the pair, or of its witness)."""
    f = value[1]
    return value[0] == "never" or (isinstance(f, Finding) and f.code != CODES["timeout"])


def _strip(f: Finding) -> Finding:
    return dataclasses.replace(f, spans=())


def _resolved(ctx: Context, goals: _Goals, pairs: list[Pair]) -> list[Resolution]:
    """The ordered pairs that fire together when no priority defeats anything, by order."""
    order = ctx.corpus.priorities.pairs
    ordered = {p.name: p for p in pairs
               if (p.left, p.right) in order or (p.right, p.left) in order}
    if not ordered:
        return []
    formulas = {n: goals.pair(p, applicable=True) for n, p in ordered.items()}
    met, _never, _unknown = cover(ctx.ground.solver, formulas)
    out = []
    for n in sorted(met):
        p = ordered[n]
        hi, lo = (p.left, p.right) if (p.left, p.right) in order else (p.right, p.left)
        out.append(Resolution(hi, lo, str(p.constraint)))
    return out


def _unexplained(ctx: Context, seconds: float) -> Finding:
    """A constraint breaks in some scene, yet no candidate pair fires together (a gap in the
    pair enumeration): an unknown, so the check does not pass."""
    return Finding("conflicts", CODES["timeout"], "conflicts: a conclusion constraint breaks in "
                   f"a scene of up to {ctx.options.bound} entities, but no pair of rules "
                   "accounts for it; the answer is unknown",
                   Verdict(SZS.GAVE_UP, ctx.options.bound, seconds, "unexplained violation"),
                   (), (), help="please report this with the corpus")


def _note(pairs: int, apart: int, resolved: int, ctx: Context) -> str:
    word = "pair" if pairs == 1 else "pairs"
    text = (f"{pairs} {word} of rules with exclusive conclusions; {apart} never fire "
            f"together in a scene of up to {ctx.options.bound} entities")
    if resolved:
        text += (f"; {resolved} fire together and a priority resolves them" if resolved > 1
                 else "; 1 fires together and a priority resolves it")
    return text


def _encoding(ctx: Context) -> str:
    return (f"ground over {ctx.options.bound} entities, Clark completion of the derived "
            "predicates (the closure's stratified reading)")


# ---- candidate pairs ------------------------------------------------------------------------
def candidate_pairs(ctx: Context) -> list[Pair]:
    """Pairs of rules whose head patterns can meet a conclusion constraint with sorts that can
    share an entity (a pair and its mirror under a symmetric constraint are one pair)."""
    heads = _heads(ctx)
    inhabited = [s for s in ctx.vocab.sorts if s not in empty_sorts(ctx.vocab)]
    out: dict[tuple[str, str, str], Pair] = {}
    for c in conclusion_exclusions(ctx.vocab, derived_heads(ctx.program)):
        symmetric = _symmetric(c)
        for (r1, a1), (r2, a2) in itertools.product(heads.get(c.left_name, []),
                                                    heads.get(c.right_name, [])):
            if symmetric and r1 > r2:
                continue
            if _sorts_meet(ctx.vocab, inhabited, c, a1, a2):
                out.setdefault((str(c), r1, r2), Pair(c, r1, r2))
    return [out[k] for k in sorted(out)]


def _heads(ctx: Context) -> dict[str, list[tuple[str, tuple[str | None, ...]]]]:
    """Conclusion predicate -> (rule id, sort of each head argument), once per rule."""
    out: dict[str, list[tuple[str, tuple[str | None, ...]]]] = {}
    for r in ctx.rules:
        sorts = dict(r.sorts)
        for h in r.logic.heads:
            entry = (r.id, tuple(sorts.get(a) for a in h.atom.args))
            if entry not in out.setdefault(h.name, []):
                out[h.name].append(entry)
    return out


def _symmetric(c: Constraint) -> bool:
    """The constraint reads the same with its sides swapped (must Yield(x,y), must Yield(y,x))."""
    return c.left_name == c.right_name


def _sorts_meet(vocab: Vocabulary, inhabited: list[str], c: Constraint,
                a1: tuple[str | None, ...], a2: tuple[str | None, ...]) -> bool:
    wanted: dict[str, list[str]] = {}
    for pattern, sorts in ((c.left, a1), (c.right, a2)):
        for var, sort in zip(pattern.args, sorts):
            if sort is not None:
                wanted.setdefault(var, []).append(sort)
    return all(any(all(vocab.is_subsort(s, w) for w in ws) for s in inhabited)
               for ws in wanted.values())


# ---- goals on the grounding -----------------------------------------------------------------
class _Goals:
    """Formulas over the grounding: a rule derives an atom; a pair fires together."""

    def __init__(self, g: Grounding) -> None:
        self.g = g
        self._fire: dict[tuple[str, Key, bool], z3.BoolRef | None] = {}

    def fire(self, rule_id: str, key: Key, applicable: bool = False) -> z3.BoolRef | None:
        """The rule derives the atom; with `applicable`, would derive it but for the
        priorities' defeats."""
        table = self.g.applicable if applicable and self.g.defeat_names else self.g.fires
        if (rule_id, key, applicable) not in self._fire:
            bodies = table.get((rule_id, key), [])
            self._fire[(rule_id, key, applicable)] = any_of(bodies) if bodies else None
        return self._fire[(rule_id, key, applicable)]

    def bindings(self, c: Constraint) -> list[tuple[Key, Key]]:
        """The constraint's ground instances up to renaming entities: its variables take the
        first entities, in order (a permutation of the active entities maps any scene onto one
        of these, and the encoding is symmetric under it)."""
        names = list(dict.fromkeys(c.left.args + c.right.args))
        out = []
        for values in _canonical(len(names), self.g.k):
            env = dict(zip(names, values))
            left, right = _key(c.left, env), _key(c.right, env)
            if left != right:  # one atom is not two atoms holding together
                out.append((left, right))
        return out

    def violated(self, constraints: list[Constraint]) -> z3.BoolRef:
        """Some constraint is broken by the derived atoms (whichever rules derive them)."""
        cases = []
        for c in constraints:
            for lk, rk in self.bindings(c):
                if lk in self.g.idb and rk in self.g.idb:
                    cases.append(all_of([self.g.idb[lk], self.g.idb[rk]]))
        return any_of(cases)

    def pair(self, p: Pair, applicable: bool = False) -> z3.BoolRef:
        cases = []
        for lk, rk in self.bindings(p.constraint):
            a, b = self.fire(p.left, lk, applicable), self.fire(p.right, rk, applicable)
            if a is not None and b is not None:
                cases.append(all_of([a, b]))
        return any_of(cases)

    def fired_atoms(self, p: Pair, model: z3.ModelRef) -> tuple[Key, Key] | None:
        for lk, rk in self.bindings(p.constraint):
            a, b = self.fire(p.left, lk), self.fire(p.right, rk)
            if a is not None and b is not None and z3.is_true(model.eval(all_of([a, b]), True)):
                return lk, rk
        return None


def _canonical(n: int, k: int) -> list[tuple[int, ...]]:
    """Tuples of n entity indices whose distinct values first appear as 0, 1, 2, ..."""
    out = []
    for values in itertools.product(range(k), repeat=n):
        firsts = list(dict.fromkeys(values))
        if firsts == list(range(len(firsts))):
            out.append(values)
    return out


def _key(p: Pattern, env: dict[str, int]) -> Key:
    name = p.pred if p.modality is None else p.modality.prefix + p.pred
    return name, tuple(env[a] for a in p.args)


# ---- witnesses ------------------------------------------------------------------------------
def _finding(ctx: Context, goals: _Goals, p: Pair, goal: z3.BoolRef) -> Finding:
    g = ctx.ground
    lit = assume(g.solver, goal)
    witness, model, seconds = minimal_witness(g, lit)
    verdict = Verdict(SZS.SATISFIABLE, ctx.options.bound, seconds,
                      "a witness scene triggers both rules")
    rules = (p.left,) if p.left == p.right else (p.left, p.right)
    if model is None or witness is None:
        return timeout_finding("conflicts", f"the witness of rules {p.left} and {p.right}",
                               Verdict(SZS.TIMEOUT, ctx.options.bound, seconds), rules,
                               ctx.spans(rules))
    index = _names(g, model)
    atoms = goals.fired_atoms(p, model)
    la, ra = (_atom_text(k, index) for k in atoms) if atoms else ("?", "?")
    who = f"rule {p.left} concludes {la} and itself concludes {ra}" if p.left == p.right \
        else f"rule {p.left} concludes {la} and rule {p.right} concludes {ra}"
    return Finding(
        "conflicts", CODES["conflicts"],
        f"rules {p.left} and {p.right} conflict: in the witness scene {who}, which "
        f"`{p.constraint}` forbids", verdict, rules, ctx.spans(rules), witness,
        detail=(("constraint", str(p.constraint)), ("atoms", [la, ra])),
        help="declare which rule comes first (`priority HIGHER > LOWER`, docs/semantics.md), "
             "or narrow the conditions of one of them; replay: save the witness as scene.json "
             "and run `golsc-rules closure --facts scene.json`")


def minimal_witness(g: Grounding, goal: z3.BoolRef
                    ) -> tuple[Witness | None, z3.ModelRef | None, float]:
    """A scene satisfying the goal: fewest entities first, then the most general sorts, then
    a subset-minimal set of facts (every other fact absent, so the closure replays it).

    Each choice is made in a fixed order (entities in order, sorts from the most general, facts
    in sorted order, each absent when it can be), never read off a model: the witness depends
    on the question only, not on the solver's state, so it is the same in any run."""
    spent = 0.0
    size = None
    for m in range(1, g.k + 1):
        bound = g.at_most(m)
        ans = check(g.solver, [goal, *([bound] if bound is not None else [])])
        spent += ans.seconds
        if ans.result == "sat":
            size = m
            break
        if ans.result == "unknown":
            return None, None, spent
    if size is None:
        return None, None, spent
    base = [goal, *([b] if (b := g.at_most(size)) is not None else [])]
    sorts, extra = _general_sorts(g, base, size)
    spent += extra
    if sorts is None:
        return None, None, spent
    fixed = base + [g.sort_is(e, i) for e, i in enumerate(sorts)]
    facts, model, extra = _minimal_facts(g, fixed, size)
    spent += extra
    if model is None:
        return None, None, spent
    index = _names(g, model)
    ents = tuple((index[e], g.sorts[i]) for e, i in enumerate(sorts))
    return Witness(ents, tuple(_atom_text(k, index) for k in facts)), model, spent


def _general_sorts(g: Grounding, base: list[z3.BoolRef], size: int
                   ) -> tuple[list[int] | None, float]:
    """Each entity's sort in turn, the first that works in the order root first (fewest
    ancestors, then by name); None when a check gives up."""
    order = sorted(range(len(g.sorts)),
                   key=lambda i: (len(g.vocab.ancestors(g.sorts[i])), g.sorts[i]))
    spent, chosen = 0.0, list[int]()
    for e in range(size):
        for i in order:
            ans = check(g.solver, [*base, *(g.sort_is(d, c) for d, c in enumerate(chosen)),
                                   g.sort_is(e, i)])
            spent += ans.seconds
            if ans.result == "sat":
                chosen.append(i)
                break
            if ans.result == "unknown":
                return None, spent
        else:
            return None, spent
    return chosen, spent


def _minimal_facts(g: Grounding, fixed: list[z3.BoolRef], size: int
                   ) -> tuple[list[Key], z3.ModelRef | None, float]:
    """The scene facts, decided one by one in sorted order: absent when the rest can still
    follow, else present. Every fact kept is needed given the others (subset-minimal)."""
    absent = _absent(g)
    keys = sorted(g.edb)
    decided = [absent[k] for k in keys if any(a >= size for a in k[1])]
    facts: list[Key] = []
    spent = 0.0
    for k in (k for k in keys if all(a < size for a in k[1])):
        ans = check(g.solver, [*fixed, *decided, absent[k]])
        spent += ans.seconds
        if ans.result == "unknown":
            return [], None, spent
        if ans.result == "sat":
            decided.append(absent[k])
        else:
            decided.append(g.edb[k])
            facts.append(k)
    ans = check(g.solver, [*fixed, *decided])
    spent += ans.seconds
    return facts, (g.solver.model() if ans.result == "sat" else None), spent


def _absent(g: Grounding) -> dict[Key, z3.BoolRef]:
    """Not(fact) for every scene fact, built once per grounding."""
    absent: dict[Key, z3.BoolRef] = g.__dict__.setdefault("_absent", {})
    for k, v in g.edb.items():
        if k not in absent:
            absent[k] = z3.Not(v)
    return absent


def _own_sort(g: Grounding, model: z3.ModelRef, e: int) -> int:
    return next(i for i in range(len(g.sorts)) if z3.is_true(model.eval(g.sort_is(e, i), True)))


def _names(g: Grounding, model: z3.ModelRef) -> dict[int, str]:
    """Entity index -> a readable name from its sort (v1, p1, sb1, ...)."""
    out: dict[int, str] = {}
    counts: dict[str, int] = {}
    for e in range(g.k):
        if not z3.is_true(model.eval(g.act[e], True)):
            continue
        sort = g.sorts[_own_sort(g, model, e)]
        prefix = "".join(w[0] for w in re.split(r"_+", sort) if w) or "e"
        counts[prefix] = counts.get(prefix, 0) + 1
        out[e] = f"{prefix}{counts[prefix]}"
    return out


def _atom_text(key: Key, names: dict[int, str]) -> str:
    return f"{key[0]}({', '.join(names.get(a, f'e{a}') for a in key[1])})"


