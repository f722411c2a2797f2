"""The corpus checks on the uninterpreted-sort encoding (consistency, redundancy, vacuity,
equivalence), with bounded grounding where a derived premise or an exception needs the
closure's reading of the program (vacuity)."""

from __future__ import annotations

import copy
import dataclasses
import time

import z3

from golsc_rules.errors import GolscError
from golsc_rules.ir.build import build_rule_logic
from golsc_rules.ir.program import Clause, Kind, Program, lower
from golsc_rules.ir.rules import Rule
from golsc_rules.logic.context import Context
from golsc_rules.logic.fol import FolEncoding
from golsc_rules.logic.ground import any_of
from golsc_rules.logic.report import CODES, CheckResult, Finding, timeout_finding
from golsc_rules.logic.solver import Answer, check, minimize_core, new_solver
from golsc_rules.logic.theory import derived_heads
from golsc_rules.logic.verdict import SZS, Verdict
from golsc_rules.syntax.english import parse_english_rule

UNBOUNDED = "uninterpreted sort, MBQI (unbounded)"


# ---- consistency --------------------------------------------------------------------------------
def consistency(ctx: Context) -> CheckResult:
    """Rules (read classically) + sort axioms + exclusions, with every sort inhabited."""
    start = time.perf_counter()
    enc = ctx.fol
    s = new_solver(ctx.options.timeout, quantified=True)
    s.add(enc.axioms())
    s.add(enc.sort_witnesses())
    labels: dict[str, tuple[str, object]] = {}
    lits = []
    for r in ctx.rules:
        lit = z3.Bool(f"rule:{r.id}")
        s.add(z3.Implies(lit, enc.rule(r.id)))
        labels[str(lit)] = ("rule", r.id)
        lits.append(lit)
    for i, (c, formula) in enumerate(enc.constraints(derived_heads(ctx.program))):
        lit = z3.Bool(f"constraint:{i}")
        s.add(z3.Implies(lit, formula))
        labels[str(lit)] = ("constraint", c)
        lits.append(lit)
    ans = check(s, lits)
    findings, unknown = [], []
    if ans.result == "unsat":
        core, extra = minimize_core(s, list(s.unsat_core()))
        rules = tuple(str(labels[str(c)][1]) for c in core if labels[str(c)][0] == "rule")
        constraints = [labels[str(c)][1] for c in core if labels[str(c)][0] == "constraint"]
        verdict = Verdict(SZS.UNSATISFIABLE, None, ans.seconds + extra,
                          "minimal unsatisfiable core")
        spans = ctx.spans(rules) + tuple(getattr(c, "span", None) for c in constraints)
        with_ = f" with {', '.join(map(str, constraints))}" if constraints else ""
        findings.append(Finding(
            "consistency", CODES["consistency"],
            f"the rules {', '.join(rules)} cannot all hold{with_}: in every world with a road "
            "user of each sort they conclude duties that exclude each other", verdict, rules,
            spans, detail=(("core", list(rules)), ("constraints", [str(c) for c in constraints])),
            help="add an exception to one of these rules, or narrow its conditions"))
    elif ans.result == "unknown":
        unknown.append(timeout_finding("consistency", "the whole corpus",
                                       ans.satisfiability(None), (), ()))
    return CheckResult("consistency", 1, tuple(findings), tuple(unknown),
                       time.perf_counter() - start, UNBOUNDED)


# ---- redundancy ---------------------------------------------------------------------------------
def redundancy(ctx: Context) -> CheckResult:
    """Is a rule entailed by the others (classically, from the scene axioms only)?

    Classical entailment from the other rules implies that removing the rule changes no
    closure: the perfect model without it already satisfies it (docs/semantics.md)."""
    start = time.perf_counter()
    enc = ctx.fol
    s = new_solver(ctx.options.timeout, quantified=True)
    s.add(enc.axioms())
    active = {r.id: z3.Bool(f"rule:{r.id}") for r in ctx.rules}
    for r in ctx.rules:
        s.add(z3.Implies(active[r.id], enc.rule(r.id)))
    graph = _Dependencies(ctx.program)
    findings, unknown = [], []
    for r in ctx.rules:
        negated = z3.Bool(f"not:{r.id}")
        consts = {v: enc.const(f"sk_{_safe(r.id)}_{v}") for v in _rule_vars(enc, r.id)}
        s.add(z3.Implies(negated, enc.violated(r.id, consts)))
        others = [active[o] for o in graph.relevant(r.id) if o != r.id]
        ans = check(s, [negated, *others])
        verdict = ans.validity(None)
        if ans.result == "unsat":
            core = [c for c in s.unsat_core() if str(c) != str(negated)]
            core, extra = minimize_core(s, core, [negated])
            by = tuple(str(c).removeprefix("rule:") for c in core)
            verdict = dataclasses.replace(verdict, seconds=verdict.seconds + extra)
            findings.append(Finding(
                "redundancy", CODES["redundancy"],
                f"rule {r.id} is redundant: {_list(by) or 'the vocabulary axioms'} already "
                "conclude everything it concludes, in every scene", verdict, (r.id, *by),
                ctx.spans((r.id, *by)), detail=(("entailed_by", list(by)),),
                help="remove the rule, or make it say something the others do not"))
        elif ans.result == "unknown":
            unknown.append(timeout_finding("redundancy", f"rule {r.id}", verdict, (r.id,),
                                           ctx.spans((r.id,))))
    return CheckResult("redundancy", len(ctx.rules), tuple(findings), tuple(unknown),
                       time.perf_counter() - start, UNBOUNDED)


class _Dependencies:
    """Which rules can matter for a rule's entailment: those concluding a derived predicate it
    mentions, closed under what they mention in turn."""

    def __init__(self, program: Program) -> None:
        self.heads: dict[str, set[str]] = {}
        self.uses: dict[str, set[str]] = {}
        aux = {a.name: a for a in program.auxiliaries}
        for c in program.clauses:
            if c.head.pred in aux:
                continue
            self.heads.setdefault(c.rule_id, set()).add(c.head.pred)
            used = self.uses.setdefault(c.rule_id, set())
            for x in c.body:
                if x.naf:
                    used.update(y.pred for d in aux[x.pred].disjuncts for y in d
                                if y.kind is Kind.DERIVED)
                elif x.kind is Kind.DERIVED:
                    used.add(x.pred)

    def relevant(self, rule_id: str) -> list[str]:
        preds = set(self.heads.get(rule_id, ())) | self.uses.get(rule_id, set())
        chosen: set[str] = set()
        changed = True
        while changed:
            changed = False
            for r, heads in self.heads.items():
                if r not in chosen and heads & preds:
                    chosen.add(r)
                    preds |= self.uses.get(r, set())
                    changed = True
        return sorted(chosen)


def _rule_vars(enc: FolEncoding, rule_id: str) -> list[str]:
    return list(dict.fromkeys(v for c in enc.rule_clauses(rule_id) for v in c.head.args))


def _safe(rule_id: str) -> str:
    return rule_id.replace("-", "_")


def _list(ids: tuple[str, ...]) -> str:
    return ", ".join(ids[:-1]) + (" and " if len(ids) > 1 else "") + ids[-1] if ids else ""


# ---- vacuity ------------------------------------------------------------------------------------
def vacuity(ctx: Context) -> CheckResult:
    """A rule whose premises cannot hold together (unbounded, derived premises free), or that
    can never fire in a scene (bounded, with the closure's reading: derived premises need a
    rule that derives them, and the exception must not hold)."""
    start = time.perf_counter()
    enc = ctx.fol
    s = new_solver(ctx.options.timeout, quantified=True)
    s.add(enc.axioms())
    findings, unknown, alive = [], [], []
    for r in ctx.rules:
        lit = z3.Bool(f"premises:{r.id}")
        s.add(z3.Implies(lit, _premises(enc, r.id)))
        ans = check(s, [lit])
        if ans.result == "unsat":
            findings.append(Finding(
                "vacuity", CODES["vacuity"], f"rule {r.id} is vacuous: its conditions cannot hold "
                "together under the vocabulary's sorts and exclusions", ans.satisfiability(None),
                (r.id,), ctx.spans((r.id,)), help="drop the condition that clashes with the "
                "others, or fix the sorts or exclusions that forbid it"))
        elif ans.result == "unknown":
            unknown.append(timeout_finding("vacuity", f"rule {r.id}", ans.satisfiability(None),
                                           (r.id,), ctx.spans((r.id,))))
        else:
            alive.append(r)
    needs_closure = [r for r in alive if _needs_closure(ctx, r.id)]
    f2, u2 = _never_fires(ctx, needs_closure)
    return CheckResult("vacuity", len(ctx.rules), tuple(findings + f2), tuple(unknown + u2),
                       time.perf_counter() - start,
                       f"{UNBOUNDED}; then ground over {ctx.options.bound} entities "
                       "with completion for rules with derived premises or exceptions")


def _premises(enc: FolEncoding, rule_id: str) -> z3.BoolRef:
    clauses = enc.rule_clauses(rule_id)
    first = clauses[0].head
    same = [c for c in clauses if c.head == first]
    args = [enc.const(f"pr_{_safe(rule_id)}_{i}") for i in range(len(first.args))]
    return enc.firing(same, args, premises_only=True)


def _needs_closure(ctx: Context, rule_id: str) -> bool:
    return any(x.naf or x.kind is Kind.DERIVED for c in ctx.program.clauses
               if c.rule_id == rule_id for x in c.body)


def _never_fires(ctx: Context, rules: list[Rule]) -> tuple[list[Finding], list[Finding]]:
    """Covering: ask for a scene where some undecided rule fires; mark every rule that fires in
    it; repeat until no undecided rule can fire (or the solver gives up)."""
    if not rules:
        return [], []
    g = ctx.ground
    fires = {r.id: any_of([b for (rid, _), bodies in g.fires.items() if rid == r.id
                           for b in bodies]) for r in rules}
    premises = {r.id: any_of(g.premises.get(r.id, [])) for r in rules}
    never, unknown = _cover(g.solver, fires)
    findings, unknowns = [], []
    bound = ctx.options.bound
    for rid, ans in never.items():
        held = check(g.solver, [_assume(g.solver, premises[rid])])
        if held.result == "unsat":
            why = "its premises never hold together in a scene: a derived premise is never " \
                  "concluded with the others"
        else:
            why = "its exception holds whenever its premises do"
        findings.append(Finding("vacuity", CODES["vacuity"], f"rule {rid} never fires: {why}",
                                ans.satisfiability(bound), (rid,), ctx.spans((rid,)),
                                help="check the exception and the rules the premises rely on"))
    for rid, ans in unknown.items():
        unknowns.append(timeout_finding("vacuity", f"rule {rid}", ans.satisfiability(bound),
                                        (rid,), ctx.spans((rid,))))
    return findings, unknowns


_ASSUME = [0]


def _assume(solver: z3.Solver, formula: z3.BoolRef) -> z3.BoolRef:
    """A fresh literal implying the formula, to ask for it as an assumption."""
    _ASSUME[0] += 1
    lit = z3.Bool(f"q!{_ASSUME[0]}")
    solver.add(z3.Implies(lit, formula))
    return lit


def _cover(solver: z3.Solver, goals: dict[str, z3.BoolRef]
           ) -> tuple[dict[str, Answer], dict[str, Answer]]:
    """Goals no model satisfies (with the final unsat answer), and those left unknown."""
    undecided = dict(goals)
    while undecided:
        ans = check(solver, [_assume(solver, any_of(list(undecided.values())))])
        if ans.result == "unsat":
            return {k: ans for k in undecided}, {}
        if ans.result == "unknown":
            return _one_by_one(solver, undecided)
        model = solver.model()
        hit = [k for k, f in undecided.items() if z3.is_true(model.eval(f, True))]
        for k in hit:
            del undecided[k]
    return {}, {}


def _one_by_one(solver: z3.Solver, goals: dict[str, z3.BoolRef]
                ) -> tuple[dict[str, Answer], dict[str, Answer]]:
    never, unknown = {}, {}
    for k, f in goals.items():
        ans = check(solver, [_assume(solver, f)])
        if ans.result == "unsat":
            never[k] = ans
        elif ans.result == "unknown":
            unknown[k] = ans
    return never, unknown


# ---- equivalence --------------------------------------------------------------------------------
def equivalence(ctx: Context) -> CheckResult:
    """Each rule written in both forms: do its FOL and English forms fire on the same scenes
    with the same conclusions? (Z3 equivalence of the lowered clauses, unbounded.)"""
    start = time.perf_counter()
    enc = ctx.fol
    s = new_solver(ctx.options.timeout, quantified=True)
    s.add(enc.axioms())
    findings, unknown, asked = [], [], 0
    for a, rf in ctx.corpus.ast_rules:
        rule = ctx.corpus.rule(a.rule_id)
        if rule is None or not a.fol or not a.english or ctx.corpus.english is None:
            continue
        english = _english_rule(ctx, rule, a, rf.source)
        if english is None:
            continue
        asked += 1
        found, ans = _compare(ctx, s, enc, rule, english)
        if found is not None:
            findings.append(found)
        elif ans is not None and ans.result == "unknown":
            unknown.append(timeout_finding("equivalence", f"rule {rule.id}", ans.validity(None),
                                           (rule.id,), ctx.spans((rule.id,))))
    return CheckResult("equivalence", asked, tuple(findings), tuple(unknown),
                       time.perf_counter() - start, UNBOUNDED)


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
        ans = check(s, [_assume(s, z3.Xor(phi_f, phi_e))])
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
