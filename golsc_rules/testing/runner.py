"""Run corpus regression cases through the closure engine.

For each case: the closure of its scene; an `expect` goal passes when it is derived (and, with
`by`, when some proof of it uses every listed rule); a `reject` goal passes when it is not
derived. A goal that should follow and does not is explained by the rules that conclude it:
for each, the premises missing from the scene or the closure, or the exception that held.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable, Iterator, Sequence

from golsc_rules.closure import Closure, Engine
from golsc_rules.ir.cases import Case, Goal
from golsc_rules.ir.program import Clause, Kind, Lit
from golsc_rules.testing.results import CaseResult, GoalResult, ProofStep, SuiteResult

Facts = dict[str, list[tuple[str, ...]]]
Env = dict[str, str]

_SEARCH_LIMIT = 20000  # [matching steps] per clause, a guard against pathological bodies
_ALTERNATIVES = 64  # derivations of one atom tried when looking for a proof that uses a rule
_SHOWN_RULES = 3  # rules explained for a goal that does not follow (required ones always)


def run_suite(engine: Engine, cases: Sequence[Case], rule_ids: Iterable[str],
              stop_on_failure: bool = False) -> SuiteResult:
    """Run every case (up to the first failure with `stop_on_failure`); coverage is counted
    over `rule_ids` (in their order)."""
    done: list[CaseResult] = []
    for c in cases:
        done.append(run_case(engine, c))
        if stop_on_failure and not done[-1].passed:
            break
    results = tuple(done)
    used: set[str] = set()
    for r in results:
        for g in r.goals:
            if g.expected and g.proof is not None:
                used.update(g.proof.rule_ids())
    ids = tuple(dict.fromkeys(rule_ids))
    return SuiteResult(results, ids, tuple(r for r in ids if r in used))


def run_case(engine: Engine, case: Case) -> CaseResult:
    closure = engine.closure(case.scene)
    checker = _Checker(engine, closure, _facts(case, closure), case.scene.sorts)
    goals = tuple(checker.goal(g) for g in case.goals)
    where = str(case.span) if case.span is not None else case.scene.path
    return CaseResult(case.id, case.title, where, goals)


def _facts(case: Case, closure: Closure) -> Facts:
    """Scene literals (``P``, ``~P``) and derived atoms (exception auxiliaries included)."""
    out: dict[str, dict[tuple[str, ...], None]] = {}
    for f in case.scene.facts:
        name = ("~" if f.negated else "") + f.atom.pred
        out.setdefault(name, {})[tuple(f.atom.args)] = None
    for a in closure.atoms(hidden=True):
        out.setdefault(a.name, {})[a.args] = None
    return {k: sorted(v) for k, v in out.items()}


class _Checker:
    """Goal checks, proofs and explanations over one case's closure."""

    def __init__(self, engine: Engine, closure: Closure, facts: Facts,
                 entities: dict[str, str]) -> None:
        self.engine = engine
        self.entities = entities
        vocab = engine.vocab
        self.sort_preds = {vocab.sort_predicate(s): s for s in vocab.sorts} if vocab else {}
        self.closure = closure
        self.facts = facts
        self.sets = {k: set(v) for k, v in facts.items()}
        self.by_head: dict[str, list[Clause]] = {}
        for c in engine.program.clauses:
            self.by_head.setdefault(c.head.pred, []).append(c)

    def holds(self, lit: Lit) -> bool:
        return lit.args in self.sets.get(lit.name, ())

    # ---- goals -------------------------------------------------------------------------------
    def goal(self, goal: Goal) -> GoalResult:
        lit = self.engine.parse_atom(str(goal.literal))
        lit = Lit(lit.pred, lit.args, Kind.DERIVED)
        text = str(lit)
        if not self.holds(lit):
            why = self.why_not(lit, goal.by) if goal.expected else ()
            return GoalResult(text, goal.expected, False, goal.by, why_not=why)
        proof = self.proof(lit, frozenset())
        if goal.by and not set(goal.by) <= set(proof.rule_ids()):
            proof = self.proof_using(lit, frozenset(goal.by), frozenset()) or proof
        unused = tuple(r for r in goal.by if r not in proof.rule_ids()) if goal.expected else ()
        return GoalResult(text, goal.expected, True, goal.by, proof, unused)

    # ---- proofs ------------------------------------------------------------------------------
    def proof(self, lit: Lit, stack: frozenset[Lit]) -> ProofStep:
        """The engine's kept derivation of a derived atom, with its derived premises' proofs."""
        d = self.closure.derivation(lit)
        assert d is not None, f"{lit} holds but has no derivation"
        return self._step(lit, d.rule_id, d.premises, d.absent,
                          lambda p: self.proof(p, stack | {lit}), stack | {lit})

    def _step(self, lit: Lit, rule_id: str, premises: Sequence[Lit], absent: Sequence[Lit],
              sub: Callable[[Lit], ProofStep | None], stack: frozenset[Lit]) -> ProofStep:
        children = tuple(sub(p) for p in premises
                         if p.kind is Kind.DERIVED and not p.naf and p not in stack)
        return ProofStep(str(lit), rule_id, tuple(map(str, premises)),
                         tuple(self.engine.exception_text(a) for a in absent),
                         tuple(c for c in children if c is not None))

    def proof_using(self, lit: Lit, wanted: frozenset[str], stack: frozenset[Lit]
                    ) -> ProofStep | None:
        """A proof of `lit` that uses as many of the wanted rules as any derivation offers
        (greedy per atom: the derivation whose sub-proofs cover most of them)."""
        best: tuple[int, ProofStep] | None = None
        for clause, env in itertools.islice(self.derivations(lit), _ALTERNATIVES):
            premises = [_ground(b, env) for b in clause.body if not b.naf]
            if any(p in stack for p in premises if p.kind is Kind.DERIVED):
                continue
            absent = [_ground(b, env) for b in clause.body if b.naf]
            step = self._step(lit, clause.rule_id, premises, absent,
                              lambda p: self.proof_using(p, wanted, stack | {lit}),
                              stack | {lit})
            score = len(wanted & set(step.rule_ids()))
            if best is None or score > best[0]:
                best = (score, step)
            if score == len(wanted):
                break
        return best[1] if best else None

    def derivations(self, lit: Lit) -> Iterator[tuple[Clause, Env]]:
        """Every clause grounding that derives `lit` in this closure."""
        for clause in self.by_head.get(lit.pred, []):
            env = _unify(clause.head, lit)
            if env is None:
                continue
            for full in self._match(clause.body, 0, env):
                if not any(self.holds(_ground(b, full)) for b in clause.body if b.naf):
                    yield clause, full

    def _match(self, body: tuple[Lit, ...], i: int, env: Env) -> Iterator[Env]:
        while i < len(body) and body[i].naf:
            i += 1
        if i == len(body):
            yield env
            return
        for bound in self._options(body[i], env):
            yield from self._match(body, i + 1, bound)

    def _options(self, pattern: Lit, env: Env) -> list[Env]:
        out = []
        for args in self.facts.get(pattern.name, ()):
            e = _extend(env, pattern.args, args)
            if e is not None:
                out.append(e)
        return out

    # ---- explanations ------------------------------------------------------------------------
    def why_not(self, lit: Lit, required: Sequence[str] = (), depth: int = 0) -> tuple[str, ...]:
        """For each rule concluding `lit` (required ones first, then the nearest misses): the
        premises that are missing or the exception that holds."""
        clauses = self.by_head.get(lit.pred, [])
        if not clauses:
            return (f"no rule concludes {lit.pred}",)
        per_rule: dict[str, tuple[int, list[str]]] = {}
        for clause in clauses:
            env = _unify(clause.head, lit)
            if env is None:
                continue
            found = self._nearest(clause, env, depth)
            if found is None:
                continue
            old = per_rule.get(clause.rule_id)
            if old is None or found[0] < old[0]:
                per_rule[clause.rule_id] = found
        order = sorted(per_rule, key=lambda r: (r not in required, per_rule[r][0], r))
        shown = [r for r in order if r in required] or order[:_SHOWN_RULES]
        lines = []
        for r in shown:
            first, *rest = per_rule[r][1]
            lines.append(f"{r}: {first}")
            lines.extend("  " + x for x in rest)
        more = len(order) - len(shown)
        if more > 0:
            lines.append(f"({more} more rule{'s' if more != 1 else ''} conclude {lit.pred})")
        return tuple(lines)

    def _nearest(self, clause: Clause, env: Env, depth: int) -> tuple[int, list[str]] | None:
        """What keeps the clause from firing on `env`, at its closest grounding: (cost, lines)."""
        found = self._closest([b for b in clause.body if not b.naf], env)
        if found is None:
            return None
        e, missing = found
        if missing:
            return len(missing), self._missing_lines(missing, e, depth)
        held = [_ground(b, e) for b in clause.body if b.naf and self.holds(_ground(b, e))]
        if held:
            return 1, [f"exception holds: {self._exception(h)}" for h in held]
        return None  # it fires: not a miss (cannot happen for a goal that does not hold)

    def _closest(self, body: list[Lit], env: Env) -> tuple[Env, list[Lit]] | None:
        """The grounding of the positive literals that leaves the fewest of them unmatched
        (depth-first, body order, facts sorted: the first such grounding is kept)."""
        best: list[tuple[Env, list[Lit]]] = []
        steps = [0]

        def walk(i: int, e: Env, missing: list[Lit]) -> None:
            steps[0] += 1
            done = bool(best) and not best[0][1]
            if done or steps[0] > _SEARCH_LIMIT or (best and len(missing) >= len(best[0][1])):
                return
            if i == len(body):
                best[:] = [(e, missing)]
                return
            options = self._options(body[i], e)
            for o in options:
                walk(i + 1, o, missing)
            if not options:
                walk(i + 1, e, [*missing, body[i]])

        walk(0, env, [])
        return best[0] if best else None

    def _missing_lines(self, missing: list[Lit], env: Env, depth: int) -> list[str]:
        lines = []
        for m in missing:
            text = _show(m, env)
            if m.kind is not Kind.DERIVED:
                lines.append(f"missing {text} ({self._absent_reason(m, env)})")
                continue
            lines.append(f"missing {text} (does not follow)")
            if depth < 1 and all(a in env for a in m.args):
                lines.extend("  " + x for x in self.why_not(_ground(m, env), (), depth + 1))
        return lines

    def _absent_reason(self, lit: Lit, env: Env) -> str:
        sort = self.sort_preds.get(lit.pred)
        entity = env.get(lit.args[0]) if sort is not None else None
        if entity is not None and entity in self.entities:
            return f"{entity} is declared {self.entities[entity]}, not {sort}"
        return "not in the scene"

    def _exception(self, aux: Lit) -> str:
        d = self.closure.derivation(Lit(aux.pred, aux.args, Kind.DERIVED))
        if d is None:
            return self.engine.exception_text(aux)
        shown = [p for p in d.premises if p.pred not in self.sort_preds] or list(d.premises)
        return " & ".join(map(str, shown))


def _unify(head: Lit, lit: Lit) -> Env | None:
    return _extend({}, head.args, lit.args)


def _extend(env: Env, pattern: tuple[str, ...], args: tuple[str, ...]) -> Env | None:
    if len(pattern) != len(args):
        return None
    out = dict(env)
    for var, val in zip(pattern, args):
        if out.setdefault(var, val) != val:
            return None
    return out


def _ground(lit: Lit, env: Env) -> Lit:
    return Lit(lit.pred, tuple(env[a] for a in lit.args), lit.kind, lit.naf)


def _show(lit: Lit, env: Env) -> str:
    """A literal with its bound variables replaced; unbound ones shown as ``?x``."""
    args = ", ".join(env.get(a, "?" + a) for a in lit.args)
    return f"{lit.name}({args})"
