"""The corpus checks: consistency (classical, one entity of each sort), redundancy and vacuity
(bounded grounding with completion, the closure's reading), equivalence of a rule's English and
FOL forms (uninterpreted sort, MBQI), and `run_checks`, which runs them with conflicts."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import z3

from golsc_rules.errors import GolscError
from golsc_rules.ir.build import build_rule_logic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.program import Clause, Kind, lower
from golsc_rules.ir.rules import Rule
from golsc_rules.logic.cache import VerdictCache
from golsc_rules.logic.classical import Classical
from golsc_rules.logic.conflicts import conflicts
from golsc_rules.logic.context import Context, Options
from golsc_rules.logic.fol import FolEncoding
from golsc_rules.logic.ground import Grounding, all_of, any_of
from golsc_rules.logic.report import CHECKS, CODES, CheckResult, Finding, Report, timeout_finding
from golsc_rules.logic.solver import Answer, assume, check, cover, minimize_core, new_solver
from golsc_rules.logic.verdict import SZS, Verdict
from golsc_rules.syntax.english import parse_english_rule

UNBOUNDED = "uninterpreted sort, MBQI (unbounded)"


# ---- consistency --------------------------------------------------------------------------------
def consistency(ctx: Context) -> CheckResult:
    """The whole corpus's consistency, from the verdict cache when no rule changed."""
    start = time.perf_counter()
    key = ctx.cones.key("consistency", [r.id for r in ctx.rules])
    hit = ctx.cache.get(key) if ctx.cache is not None else None
    if hit is None:
        ctx.say("consistency: deciding the whole corpus")
        result = _consistency(ctx)
        if ctx.cache is not None:
            ctx.cache.stats.count("consistency", ["the whole corpus"])
            ctx.cache.put(key, _strip_result(result), not result.unknown)
        return result
    return dataclasses.replace(hit, findings=_relocate(ctx, hit.findings),
                               unknown=_relocate(ctx, hit.unknown),
                               seconds=time.perf_counter() - start)


def _strip_result(result: CheckResult) -> CheckResult:
    return dataclasses.replace(result, findings=tuple(dataclasses.replace(f, spans=())
                                                      for f in result.findings),
                               unknown=tuple(dataclasses.replace(f, spans=())
                                             for f in result.unknown))


def _relocate(ctx: Context, found: Iterable[object]) -> tuple[Finding, ...]:
    """Findings (from the cache, without spans) with the spans of their rules as they are now."""
    return tuple(dataclasses.replace(f, spans=ctx.spans(f.rules)) for f in found
                 if isinstance(f, Finding))


def _consistency(ctx: Context) -> CheckResult:
    """Rules read classically + scene axioms + conclusion constraints, over one entity of each
    inhabited sort: satisfiable, or a minimal unsat core of rules and constraints."""
    start = time.perf_counter()
    enc = Classical(ctx.vocab, ctx.program, ctx.options.timeout, ctx.options.rlimit).build()
    labels: dict[str, tuple[str, object]] = {str(lit): ("rule", rid)
                                             for rid, lit in enc.rule_lit.items()}
    labels.update({k: ("constraint", c) for k, (c, _) in enc.constraint_lit.items()})
    lits = [*enc.rule_lit.values(), *(lit for _, lit in enc.constraint_lit.values())]
    ans = check(enc.solver, lits)
    findings, unknown = [], []
    if ans.result == "unsat":
        core, extra = minimize_core(enc.solver, list(enc.solver.unsat_core()))
        kinds = [labels[str(c)] for c in core]
        rules = tuple(sorted(str(v) for k, v in kinds if k == "rule"))
        constraints = [v for k, v in kinds if k == "constraint"]
        verdict = Verdict(SZS.UNSATISFIABLE, enc.k, ans.seconds + extra,
                          "minimal unsatisfiable core, one entity of each sort")
        with_ = f" with `{'`, `'.join(map(str, constraints))}`" if constraints else ""
        findings.append(Finding(
            "consistency", CODES["consistency"],
            f"the rules {_list(rules)} cannot all hold{with_}: with a road user of each sort "
            "they conclude duties that exclude each other", verdict, rules, ctx.spans(rules),
            detail=(("core", list(rules)), ("constraints", [str(c) for c in constraints])),
            help="add an exception to one of these rules, or narrow its conditions"))
    elif ans.result == "unknown":
        unknown.append(timeout_finding("consistency", "the whole corpus",
                                       ans.satisfiability(enc.k), (), ()))
    return CheckResult("consistency", 1, tuple(findings), tuple(unknown),
                       time.perf_counter() - start,
                       f"classical reading over {enc.k} entities, one of each sort")


# ---- redundancy ---------------------------------------------------------------------------------
def redundancy(ctx: Context) -> CheckResult:
    """Is every conclusion a rule draws, in every scene of up to k entities, also drawn by
    another rule? Then removing the rule changes no closure (the completion of the program
    without it has the same unique model). With a verdict cache, only the rules whose group
    (the rules sharing a conclusion with it) has a changed cone are decided."""
    start = time.perf_counter()
    ids = [r.id for r in ctx.rules]
    keys = {r: ctx.cones.key("redundancy", ctx.cones.group(r), r) for r in ids}
    outcome = _cached(ctx, keys)
    todo = [r for r in ids if r not in outcome]
    if todo:
        ctx.say(f"redundancy: deciding {len(todo)} of {len(ids)} rules")
        sub = _sub(ctx, [g for r in todo for g in ctx.cones.group(r)])
        decided = _redundancy(sub, todo)
        _store(ctx, "redundancy", keys, decided)
        outcome.update(decided)
    ctx.fired.update(r for r in ids if outcome[r][0] == "met")  # a rule that matters fires
    found = [outcome[r] for r in sorted(outcome)]
    findings = [_relocate(ctx, (o[1],))[0] for o in found if o[0] == "finding"]
    unknowns = [_relocate(ctx, (o[1],))[0] for o in found if o[0] == "unknown"]
    notes = tuple(str(o[1]) for o in found if o[0] == "note")
    return CheckResult("redundancy", len(ctx.rules), tuple(findings), tuple(unknowns),
                       time.perf_counter() - start, _ground_encoding(ctx), notes)


Outcome = tuple[str, object]


def _cached(ctx: Context, keys: dict[str, str]) -> dict[str, Outcome]:
    if ctx.cache is None:
        return {}
    return {r: hit for r, k in keys.items() if (hit := ctx.cache.get(k)) is not None}


def _sub(ctx: Context, rule_ids: list[str]) -> Context:
    """The context to decide about these rules in: the whole one when its grounding is built
    already or the cones cover the corpus, else one restricted to their cones."""
    cone = ctx.cones.of(rule_ids)
    if "ground" in ctx.__dict__ or len(cone) == len(ctx.rules):
        return ctx
    return ctx.restricted(cone)


def _store(ctx: Context, check: str, keys: dict[str, str], decided: dict[str, Outcome]) -> None:
    if ctx.cache is None:
        return
    ctx.cache.stats.count(check, sorted(decided))
    for r, value in decided.items():
        ctx.cache.put(keys[r], value, value[0] != "unknown")


def _redundancy(ctx: Context, todo: list[str]) -> dict[str, Outcome]:
    """The outcome of each rule of `todo`: met (it matters), skip (it never fires: vacuity's
    finding), note (a restatement), finding or unknown (findings without spans)."""
    g = ctx.ground
    sharing = _shares_heads(g)
    goals = {r: _matters(g, r) if r in sharing else _fires_at_all(g, r) for r in todo}
    met, never, unknown = cover(g.solver, goals)
    out: dict[str, Outcome] = {r: ("met", None) for r in met}
    for rid, ans in sorted(never.items()):
        if check(g.solver, [assume(g.solver, _fires_at_all(g, rid))]).result != "sat":
            out[rid] = ("skip", None)  # a rule that never fires is reported by the vacuity check
            continue
        by, extra = _entailed_by(g, rid)
        general = restates(ctx, rid, by)
        if general:
            out[rid] = ("note", f"{rid} restates {_list(general)} in a narrower case of another "
                        "handbook section (kept for its citation; not a finding)")
            continue
        by, more = _chain(ctx, rid, by)
        verdict = ans.validity(ctx.options.bound)
        verdict = dataclasses.replace(verdict, seconds=verdict.seconds + extra + more)
        verb = "concludes" if len(by) == 1 else "conclude"
        out[rid] = ("finding", Finding(
            "redundancy", CODES["redundancy"],
            f"rule {rid} is redundant: {_list(by) or 'the other rules'} already {verb} "
            f"everything it concludes, in every scene of up to {ctx.options.bound} entities",
            verdict, (rid, *by), (), detail=(("entailed_by", list(by)),),
            help="remove the rule, or make it say something the others do not"))
    for rid, ans in unknown.items():
        out[rid] = ("unknown", timeout_finding("redundancy", f"rule {rid}",
                                               ans.validity(ctx.options.bound), (rid,), ()))
    return out


def _chain(ctx: Context, rule_id: str, by: tuple[str, ...]) -> tuple[tuple[str, ...], float]:
    """`by` and every other rule the covering needs: the rules the covering rules rely on
    (outside the rule's own cone), each kept when the rule matters again without it
    (deletion-based, one grounding per candidate; findings are rare)."""
    start = time.perf_counter()
    cones = ctx.cones
    base = set(cones.cone(rule_id)) | set(by)
    keep = sorted(cones.of(by) - base)
    for x in list(keep):
        trial = base | (set(keep) - {x})
        g = ctx.restricted(trial).ground
        if check(g.solver, [assume(g.solver, _matters(g, rule_id))]).result == "unsat":
            keep.remove(x)
    return tuple(sorted(set(by) | set(keep))), time.perf_counter() - start


def restates(ctx: Context, rule_id: str, by: tuple[str, ...]) -> tuple[str, ...]:
    """The rules of `by` that the rule restates in a narrower case: each of its clauses has the
    head and a superset of the premises of a clause of one of them, and each of them cites
    another handbook section. Empty when the rule is not such a restatement."""
    rule = ctx.corpus.rule(rule_id)
    others = [ctx.corpus.rule(r) for r in by]
    if rule is None or any(o is None or o.citation.handbook == rule.citation.handbook
                           for o in others):
        return ()
    used: set[str] = set()
    for c in _concluding(ctx, rule_id):
        general = next((d.rule_id for r in by for d in _concluding(ctx, r)
                        if d.head == c.head and _premises_of(d) <= _premises_of(c)), None)
        if general is None:
            return ()
        used.add(general)
    return tuple(sorted(used))


def _concluding(ctx: Context, rule_id: str) -> list[Clause]:
    return [c for c in ctx.program.clauses if c.rule_id == rule_id and not c.head.hidden]


def _premises_of(c: Clause) -> frozenset[object]:
    return frozenset(x for x in c.body if not x.naf)


def _ground_encoding(ctx: Context) -> str:
    return (f"ground over {ctx.options.bound} entities, Clark completion of the derived "
            "predicates (the closure's stratified reading)")


def _matters(g: Grounding, rule_id: str, others: dict[str, z3.BoolRef] | None = None
             ) -> z3.BoolRef:
    """Some scene where the rule derives an atom that no other rule derives (with `others`,
    another rule's support counts only when its literal is assumed)."""
    cases: list[z3.BoolRef] = []
    for (rid, key), bodies in g.fires.items():
        if rid != rule_id or not canonical(key[1]):
            continue
        support = [b if others is None else all_of([others[inst.clause.rule_id], b])
                   for b, inst in zip(g.support[key], g.instances[key])
                   if inst.clause.rule_id != rule_id]
        unsupported = z3.Not(any_of(support)) if support else None
        cases.extend(all_of([b, unsupported]) if unsupported is not None else b for b in bodies)
    return any_of(cases)


def _shares_heads(g: Grounding) -> set[str]:
    """Rules with a conclusion some other rule also draws (only those can be redundant)."""
    by_pred: dict[str, set[str]] = {}
    for (rid, key) in g.fires:
        by_pred.setdefault(key[0], set()).add(rid)
    return {r for rules in by_pred.values() if len(rules) > 1 for r in rules}


def _fires_at_all(g: Grounding, rule_id: str) -> z3.BoolRef:
    return any_of([b for (rid, key), bodies in g.fires.items()
                   if rid == rule_id and canonical(key[1]) for b in bodies])


def canonical(args: tuple[int, ...]) -> bool:
    """The entities of a head in first-appearance order 0, 1, ...: renaming the active entities
    maps any firing onto such a head, and the grounding is symmetric under renaming, so the
    checks ask only about these instances."""
    firsts = list(dict.fromkeys(args))
    return firsts == list(range(len(firsts)))


def _entailed_by(g: Grounding, rule_id: str) -> tuple[tuple[str, ...], float]:
    """A subset-minimal set of other rules that still covers every conclusion of the rule: the
    minimized unsat core over one literal per other rule."""
    keys = {key for (rid, key) in g.fires if rid == rule_id and canonical(key[1])}
    names = sorted({inst.clause.rule_id for key in keys for inst in g.instances[key]}
                   - {rule_id})
    lits = {r: z3.Bool(f"by!{rule_id}!{r}") for r in {i.clause.rule_id for key in keys
                                                       for i in g.instances[key]}}
    goal = assume(g.solver, _matters(g, rule_id, lits))
    ans = check(g.solver, [goal, *(lits[n] for n in names)])
    if ans.result != "unsat":
        return tuple(names), ans.seconds
    core = [c for c in g.solver.unsat_core() if str(c) != str(goal)]
    core, extra = minimize_core(g.solver, core, [goal])
    prefix = f"by!{rule_id}!"
    return tuple(sorted(str(c).removeprefix(prefix) for c in core)), ans.seconds + extra


def _safe(rule_id: str) -> str:
    return rule_id.replace("-", "_")


def _list(ids: tuple[str, ...]) -> str:
    return ", ".join(ids[:-1]) + (" and " if len(ids) > 1 else "") + ids[-1] if ids else ""


# ---- vacuity ------------------------------------------------------------------------------------
def vacuity(ctx: Context) -> CheckResult:
    """A rule that fires in no scene of up to k entities (with the closure's reading: derived
    premises need a rule that derives them, and the exception must not hold). For a rule whose
    premises are all observable and that has no exception, k entities are enough for every
    scene: its verdict is unbounded. With a verdict cache, only the rules whose cone changed
    (and that redundancy did not already see firing) are decided."""
    start = time.perf_counter()
    ids = [r.id for r in ctx.rules if r.id not in ctx.fired]
    keys = {r: ctx.cones.key("vacuity", [r], r) for r in ids}
    outcome = _cached(ctx, keys)
    todo = [r for r in ids if r not in outcome]
    if todo:
        ctx.say(f"vacuity: deciding {len(todo)} of {len(ctx.rules)} rules")
        sub = _sub(ctx, todo)
        decided = _vacuity(sub, todo)
        _store(ctx, "vacuity", keys, decided)
        outcome.update(decided)
    ctx.fired.update(r for r, o in outcome.items() if o[0] == "met")
    found = [outcome[r] for r in sorted(outcome)]
    findings = [_relocate(ctx, (o[1],))[0] for o in found if o[0] == "finding"]
    unknowns = [_relocate(ctx, (o[1],))[0] for o in found if o[0] == "unknown"]
    return CheckResult("vacuity", len(ctx.rules), tuple(findings), tuple(unknowns),
                       time.perf_counter() - start, _ground_encoding(ctx))


def _vacuity(ctx: Context, todo: list[str]) -> dict[str, Outcome]:
    g = ctx.ground
    met, never, unknown = cover(g.solver, {r: _fires_at_all(g, r) for r in todo})
    out: dict[str, Outcome] = {r: ("met", None) for r in met}
    for rid, ans in sorted(never.items()):
        held = check(g.solver, [assume(g.solver, any_of(g.premises.get(rid, [])))])
        why = ("its premises never hold together in a valid scene" if held.result == "unsat"
               else "its exception holds whenever its premises do")
        bound = None if _exact(ctx, rid) else ctx.options.bound
        out[rid] = ("finding", Finding(
            "vacuity", CODES["vacuity"], f"rule {rid} is vacuous: {why}",
            ans.satisfiability(bound), (rid,), (),
            help="drop the condition that clashes with the others, or fix the exception or "
                 "the rules its premises rely on"))
    for rid, ans in unknown.items():
        out[rid] = ("unknown", timeout_finding("vacuity", f"rule {rid}",
                                               ans.satisfiability(ctx.options.bound), (rid,), ()))
    return out


def _exact(ctx: Context, rule_id: str) -> bool:
    """Observable premises only, no exception, no more variables than the bound."""
    clauses = [c for c in ctx.program.clauses if c.rule_id == rule_id]
    return all(x.kind is not Kind.DERIVED and not x.naf for c in clauses for x in c.body) \
        and all(len(c.variables) <= ctx.options.bound for c in clauses)


# ---- equivalence --------------------------------------------------------------------------------
def equivalence(ctx: Context) -> CheckResult:
    """Each rule written in both forms: do its FOL and English forms fire on the same scenes
    with the same conclusions? (Z3 equivalence of the lowered clauses, unbounded.)"""
    start = time.perf_counter()
    enc = ctx.fol
    s = new_solver(ctx.options.timeout, quantified=True, rlimit=ctx.options.rlimit)
    s.add(enc.axioms())
    findings: list[Finding] = []
    unknown: list[Finding] = []
    asked = 0
    for a, rf in ctx.corpus.ast_rules:
        rule = ctx.corpus.rule(a.rule_id)
        if rule is None or not a.fol or not a.english or ctx.corpus.english is None:
            continue
        english = _english_rule(ctx, rule, a, rf.source)
        if english is None:
            continue
        asked += 1
        if english.logic == rule.logic:
            continue  # the same IR: equivalent without asking the solver
        key = hashlib.sha256(repr(("equivalence", rule.id, rule.logic, rule.sorts,
                                   english.logic, english.sorts)).encode()).hexdigest()
        hit = ctx.cache.get(key) if ctx.cache is not None else None
        if hit is None:
            hit = _equivalent(ctx, s, enc, rule, english)
            if ctx.cache is not None:
                ctx.cache.stats.count("equivalence", [rule.id])
                ctx.cache.put(key, hit, hit[0] != "unknown")
        if hit[0] == "finding":
            findings.extend(_relocate(ctx, (hit[1],)))
        elif hit[0] == "unknown":
            unknown.extend(_relocate(ctx, (hit[1],)))
    return CheckResult("equivalence", asked, tuple(findings), tuple(unknown),
                       time.perf_counter() - start, UNBOUNDED)


def _equivalent(ctx: Context, s: z3.Solver, enc: FolEncoding, rule: Rule, english: Rule
                ) -> Outcome:
    found, ans = _compare(ctx, s, enc, rule, english)
    if found is not None:
        return ("finding", dataclasses.replace(found, spans=()))
    if ans is not None and ans.result == "unknown":
        return ("unknown", timeout_finding("equivalence", f"rule {rule.id}", ans.validity(None),
                                           (rule.id,), ()))
    return ("same", None)


def _english_rule(ctx: Context, rule: Rule, a: object, src: object) -> Rule | None:
    """The rule as its English sentence states it (the corpus keeps the FOL form's IR)."""
    sentence = a.english[0]  # type: ignore[attr-defined]
    try:
        rf = parse_english_rule(ctx.corpus.english, ctx.vocab, src,  # type: ignore[arg-type]
                                sentence.content_start, sentence.span.end - 1)
    except GolscError:
        return None
    logic, sorts, _ = build_rule_logic(rf, ctx.vocab)
    if logic is None:
        return None
    return dataclasses.replace(rule, logic=logic, sorts=sorts)


def _compare(ctx: Context, s: z3.Solver, enc: FolEncoding, fol: Rule, english: Rule
             ) -> tuple[Finding | None, Answer | None]:
    try:
        prog_e = lower([english], ctx.vocab)
    except GolscError:
        return None, None
    enc_e = copy.copy(enc)
    enc_e.program, enc_e.aux = prog_e, {x.name: x for x in prog_e.auxiliaries}
    heads_f = _by_head(enc.rule_clauses(fol.id))
    heads_e = _by_head([c for c in prog_e.clauses if c.head.pred not in enc_e.aux])
    if sorted(heads_f) != sorted(heads_e):
        verdict = Verdict(SZS.COUNTER_SATISFIABLE, None, 0.0, "the conclusions differ")
        return _mismatch(ctx, fol, verdict, f"the FOL form concludes {_heads(heads_f)} but the "
                         f"English form concludes {_heads(heads_e)}"), None
    total = 0.0
    for key in heads_f:
        args = [enc.const(f"eq_{_safe(fol.id)}_{i}") for i in range(len(key[1]))]
        phi_f = enc.firing(heads_f[key], args)
        phi_e = enc_e.firing(heads_e[key], args)
        ans = check(s, [assume(s, z3.Xor(phi_f, phi_e))])
        total += ans.seconds
        if ans.result == "unknown":
            return None, ans
        if ans.result == "sat":
            model = s.model()
            which = "the FOL form fires and the English form does not" if z3.is_true(
                model.eval(phi_f, True)) else "the English form fires and the FOL form does not"
            verdict = ans.validity(None)
            text = _countermodel(enc, model, args, fol, english)
            return _mismatch(ctx, fol, verdict, f"for {key[0]}({', '.join(key[1])}) {which} "
                             f"when {text}"), ans
    return None, Answer("unsat", total)


def _by_head(clauses: list[Clause]) -> dict[tuple[str, tuple[str, ...]], list[Clause]]:
    """Clauses grouped by conclusion; a head's variables are renamed by position (a1, a2)."""
    out: dict[tuple[str, tuple[str, ...]], list[Clause]] = {}
    for c in clauses:
        pattern = tuple(f"a{c.head.args.index(v) + 1}" for v in c.head.args)
        out.setdefault((c.head.pred, pattern), []).append(c)
    return out


def _heads(heads: dict[tuple[str, tuple[str, ...]], list[Clause]]) -> str:
    return ", ".join(f"{p}({', '.join(a)})" for p, a in sorted(heads)) or "nothing"


def _mismatch(ctx: Context, rule: Rule, verdict: Verdict, why: str) -> Finding:
    return Finding("equivalence", CODES["equivalence"], f"the English and FOL forms of {rule.id} "
                   f"are not equivalent: {why}", verdict, (rule.id,), ctx.spans((rule.id,)),
                   help=f"`golsc-rules show {rule.id} --as english` renders the FOL form")


def _countermodel(enc: FolEncoding, model: z3.ModelRef, args: list[z3.ExprRef], fol: Rule,
                  english: Rule) -> str:
    """The observable facts about the head's entities that the model makes true."""
    names = {str(a): f"a{i + 1}" for i, a in enumerate(args)}
    preds = {x.name for prog in (enc.program,) for c in prog.clauses
             if c.rule_id == fol.id for x in c.body if x.kind is not Kind.DERIVED}
    del english
    facts = []
    for name in sorted(preds):
        base = name.lstrip("~")
        p = enc.vocab.predicates.get(base)
        if p is None:
            continue
        combos = [[a] for a in args] if p.arity == 1 else [[a, b] for a in args for b in args]
        for combo in combos:
            if z3.is_true(model.eval(enc.atom(name, combo), True)):
                facts.append(f"{name}({', '.join(names[str(c)] for c in combo)})")
    return ", ".join(facts) or "no condition of the FOL form holds"


# ---- all checks ---------------------------------------------------------------------------------
RUNNERS = {"consistency": consistency, "conflicts": conflicts, "redundancy": redundancy,
           "vacuity": vacuity, "equivalence": equivalence}


def run_checks(corpus: Corpus, checks: tuple[str, ...] = CHECKS,
               options: Options | None = None, cache: VerdictCache | None = None,
               progress: Callable[[str], None] | None = None) -> Report:
    """Run the named checks (in the order of CHECKS) on one prepared context; with a verdict
    cache, only what depends on a changed rule is decided, and a finding about a rule new or
    edited since the cache's latest run is located at that rule first."""
    start = time.perf_counter()
    ctx = Context(corpus, options)
    ctx.cache, ctx.progress = cache, progress
    if cache is not None:
        cache.rules = {r.id: (f"{_file(r.span)}::{r.id}",
                              hashlib.sha256(ctx.cones.text.get(r.id, "").encode()).hexdigest())
                       for r in ctx.rules}
    results = tuple(RUNNERS[c](ctx) for c in CHECKS if c in checks)
    if cache is not None:
        changed = cache.changed()
        results = tuple(_changed_first(r, changed) for r in results) if changed else results
        cache.save()
    return Report(results, time.perf_counter() - start, len(corpus.rules))


def _file(span: object) -> str:
    path = getattr(span, "path", None)
    return str(Path(path).resolve()) if path else ""


def _changed_first(result: CheckResult, changed: set[str]) -> CheckResult:
    """Each finding's rules (and spans) reordered so that a changed rule comes first."""
    def move(f: Finding) -> Finding:
        if len(f.rules) != len(f.spans) or not changed & set(f.rules) or f.rules[0] in changed:
            return f
        order = sorted(range(len(f.rules)), key=lambda i: f.rules[i] not in changed)
        return dataclasses.replace(f, rules=tuple(f.rules[i] for i in order),
                                   spans=tuple(f.spans[i] for i in order))
    return dataclasses.replace(result, findings=tuple(map(move, result.findings)),
                               unknown=tuple(map(move, result.unknown)))


_CACHE: list[tuple[Corpus, Report]] = []


def cached_report(corpus: Corpus) -> Report:
    """Every check on a corpus, run once however many lint rules ask (keyed by the object)."""
    for c, report in _CACHE:
        if c is corpus:
            return report
    report = run_checks(corpus)
    _CACHE[:] = [(corpus, report)]
    return report
