"""Entailment over one scene: does a ground goal follow from the rules and the scene's facts?

Z3 decides on the scene grounding (`Grounding(..., scene=...)`: Clark completion, closed world
for the reported facts, levels for recursive components), whose only model is the perfect
model (docs/semantics.md). A goal that follows gets a proof tree read off that model (rule ids,
the scene facts used, the derived premises proved in turn, the exceptions checked absent); a
goal that does not follow gets, for each clause that concludes its predicate, the premise that
fails or the exception that holds. `consequences` returns every derived atom Z3 proves, with one
extra check that the model is unique (the differential tests compare it with the closure).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from dataclasses import dataclass

import z3

from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Clause, Kind, Lit, Program, defeat_text
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.logic.ground import Grounding, Instance, Key, any_of
from golsc_rules.logic.solver import DEFAULT_TIMEOUT, Answer, check
from golsc_rules.logic.verdict import SZS, Verdict

MAX_BINDINGS = 50_000  # bindings of a clause's non-head variables tried when explaining


@dataclass(frozen=True)
class ProofNode:
    """One step of a proof: the atom, the rule, its scene facts, its proved derived premises and
    the exceptions found absent (each as the instantiated exception condition)."""

    atom: str
    rule_id: str
    facts: tuple[str, ...]
    premises: tuple[ProofNode, ...]
    absent: tuple[str, ...]

    def rules(self) -> tuple[str, ...]:
        """Every rule id the proof uses, sorted."""
        out = {self.rule_id}
        for p in self.premises:
            out.update(p.rules())
        return tuple(sorted(out))

    def to_json(self) -> dict[str, object]:
        return {"atom": self.atom, "rule": self.rule_id, "facts": list(self.facts),
                "premises": [p.to_json() for p in self.premises], "absent": list(self.absent)}


@dataclass(frozen=True)
class Attempt:
    """Why one clause concluding the goal's predicate does not give the goal: with the binding
    closest to firing, the premises that hold, those that fail and the exceptions that hold."""

    rule_id: str
    binding: tuple[tuple[str, str], ...]
    holds: tuple[str, ...]
    fails: tuple[str, ...]
    blocked_by: tuple[str, ...]
    defeated_by: tuple[str, ...] = ()  # the priorities whose higher rule fires

    @property
    def distance(self) -> int:
        """How many premises fail, plus one if an exception holds or a priority defeats the
        rule (0 never happens)."""
        return len(self.fails) + bool(self.blocked_by or self.defeated_by)

    def reason(self) -> str:
        if self.fails:
            return "fails: " + ", ".join(self.fails)
        parts = [f"blocked by the exception: {'; '.join(self.blocked_by)}"] \
            if self.blocked_by else []
        if self.defeated_by:
            parts.append(f"defeated: {'; '.join(self.defeated_by)}")
        return "; ".join(parts)

    def to_json(self) -> dict[str, object]:
        return {"rule": self.rule_id, "binding": dict(self.binding), "holds": list(self.holds),
                "fails": list(self.fails), "blocked_by": list(self.blocked_by),
                "defeated_by": list(self.defeated_by)}


@dataclass(frozen=True)
class Entailment:
    """The answer for one goal: Z3's verdict, and a proof or the explanation of a failure."""

    goal: str
    verdict: Verdict
    proof: ProofNode | None = None
    attempts: tuple[Attempt, ...] = ()

    @property
    def entailed(self) -> bool:
        """True only for a proved goal (Timeout and GaveUp are never entailed)."""
        return self.verdict.status is SZS.THEOREM

    def to_json(self) -> dict[str, object]:
        verdict = {**self.verdict.to_json(), "scope": "the scene"}
        return {"goal": self.goal, "entailed": self.entailed, "verdict": verdict,
                "proof": self.proof.to_json() if self.proof else None,
                "why_not": [a.to_json() for a in self.attempts]}


@dataclass(frozen=True)
class Consequences:
    """The derived atoms (auxiliaries excluded) true in the scene grounding's model, sorted,
    and the verdict of the uniqueness check: only a Theorem (no model differs on a derived
    atom) makes them exactly the entailed atoms; Timeout or GaveUp proves nothing."""

    verdict: Verdict
    atoms: tuple[tuple[str, tuple[str, ...]], ...]


def goal_name(goal: GroundLiteral) -> str:
    """The program predicate of a modal goal: `must Yield` -> `MustYield`."""
    if goal.modality is None:
        return goal.atom.pred
    return goal.modality.prefix + goal.atom.pred


# ---- entailment ---------------------------------------------------------------------------------
def entail(vocab: Vocabulary, program: Program, scene: Scene, goal: GroundLiteral,
           timeout: float = DEFAULT_TIMEOUT) -> Entailment:
    """Z3's verdict on `goal` in `scene`, with a proof tree or a countermodel explanation.
    The goal's entities must be the scene's (the caller checks them)."""
    g = Grounding(vocab, program, scene=scene, timeout=timeout).build()
    index = {n: i for i, n in enumerate(g.names)}
    key: Key = (goal_name(goal), tuple(index[a] for a in goal.atom.args))
    text = g.atom_text(*key)
    base = check(g.solver)
    if base.result != "sat":
        return Entailment(text, _no_model(base))
    model = g.solver.model()
    var = g.idb.get(key)
    if var is None:  # no ground clause concludes it: false in every model
        verdict = Verdict(SZS.COUNTER_SATISFIABLE, None, base.seconds,
                          "no ground rule instance concludes it")
        return Entailment(text, verdict, None, explain(g, program, key, model))
    ans = check(g.solver, [z3.Not(var)])
    verdict = ans.validity(None)
    if verdict.status is SZS.THEOREM:
        return Entailment(text, verdict, proof_tree(g, key, model))
    if verdict.status is SZS.COUNTER_SATISFIABLE:
        return Entailment(text, verdict, None, explain(g, program, key, g.solver.model()))
    return Entailment(text, verdict)


def consequences(vocab: Vocabulary, program: Program, scene: Scene,
                 timeout: float = DEFAULT_TIMEOUT) -> Consequences:
    """The derived atoms true in the model of the scene grounding, and one check that no other
    model flips any derived atom (so each true one is entailed, each false one is not)."""
    g = Grounding(vocab, program, scene=scene, timeout=timeout).build()
    base = check(g.solver)
    if base.result != "sat":
        return Consequences(_no_model(base), ())
    model = g.solver.model()
    values = {k: z3.is_true(model.eval(v, model_completion=True)) for k, v in g.idb.items()}
    flips = [z3.Not(v) if values[k] else v for k, v in g.idb.items()]
    ans = _flip_check(g, flips)
    verdict = ans.validity(None, "unique model" if ans.result == "unsat" else "")
    aux = {a.name for a in program.auxiliaries}
    atoms = sorted((p, tuple(g.names[i] for i in args)) for (p, args), true in values.items()
                   if true and p not in aux)
    return Consequences(Verdict(verdict.status, None, base.seconds + verdict.seconds,
                                verdict.reason), tuple(atoms))


def _no_model(base: Answer) -> Verdict:
    """A scene grounding without a model is a bug (a stratified program has one): GaveUp;
    an unknown first check is Timeout or GaveUp. Neither is ever read as entailed."""
    if base.result == "unsat":
        return Verdict(SZS.GAVE_UP, None, base.seconds, "the scene grounding has no model")
    return base.validity(None)


def _flip_check(g: Grounding, flips: list[z3.BoolRef]) -> Answer:
    g.solver.push()
    g.solver.add(any_of(flips))
    ans = check(g.solver)
    g.solver.pop()
    return ans


# ---- proofs -------------------------------------------------------------------------------------
def _true(g: Grounding, model: z3.ModelRef, key: Key) -> bool:
    var = g.idb.get(key)
    return var is not None and z3.is_true(model.eval(var, model_completion=True))


def supports(g: Grounding, model: z3.ModelRef) -> dict[Key, Instance]:
    """A well-founded support for each derived atom true in the model: the first instance whose
    positive derived premises already have one and whose exceptions are false (the rounds of
    this fixed point are the derivation depths, so proofs are as shallow as the model allows)."""
    chosen: dict[Key, Instance] = {}
    pending = sorted(k for k in g.idb if _true(g, model, k))
    while pending:
        left = []
        for key in pending:
            inst = next((i for i in g.instances.get(key, ()) if _fires(g, model, i, chosen)),
                        None)
            if inst is None:
                left.append(key)
            else:
                chosen[key] = inst
        if len(left) == len(pending):
            break  # no support (not expected in a model of the completion with levels)
        pending = left
    return chosen


def _fires(g: Grounding, model: z3.ModelRef, inst: Instance, chosen: dict[Key, Instance]
           ) -> bool:
    for lit in inst.clause.body:
        if lit.kind is not Kind.DERIVED:
            continue  # the grounding kept only instances whose scene literals hold
        k = inst.key(lit)
        if lit.naf and _true(g, model, k):
            return False
        if not lit.naf and k not in chosen:
            return False
    return True


def proof_tree(g: Grounding, key: Key, model: z3.ModelRef) -> ProofNode | None:
    """The proof of a derived atom true in the model, down to scene facts."""
    chosen = supports(g, model)
    return _node(g, key, chosen) if key in chosen else None


def _node(g: Grounding, key: Key, chosen: dict[Key, Instance]) -> ProofNode:
    inst = chosen[key]
    env = inst.env()
    facts, premises, absent = [], [], []
    for lit in inst.clause.body:
        k = inst.key(lit)
        if lit.kind is not Kind.DERIVED:
            facts.append(g.atom_text(*k))
        elif lit.naf:
            absent.append(exception_text(g.program, lit, {v: g.names[i] for v, i in env.items()}))
        else:
            premises.append(_node(g, k, chosen))
    return ProofNode(g.atom_text(*key), inst.clause.rule_id, tuple(dict.fromkeys(facts)),
                     tuple(premises), tuple(absent))


def exception_text(program: Program, lit: Lit, env: dict[str, str]) -> str:
    """What a `not _unless_...` literal stands for, on the clause's entities:
    `InsideIntersection(v1) | exists y_1. Directs(y_1, v1)`."""
    aux = program.auxiliary(lit.pred)
    args = tuple(env.get(a, a) for a in lit.args)
    if aux is None:
        return f"{lit.pred}({', '.join(args)})"
    if aux.defeater is not None:
        return defeat_text(aux, args)
    local_env = dict(zip(aux.args, args))
    parts = []
    for conj in aux.disjuncts:
        inner = " & ".join(_lit_text(b, local_env) for b in conj)
        local = list(dict.fromkeys(a for b in conj for a in b.args if a not in local_env))
        if len(conj) > 1 and (local or len(aux.disjuncts) > 1):
            inner = f"({inner})"
        parts.append(f"exists {', '.join(local)}. {inner}" if local else inner)
    return " | ".join(parts)


def _lit_text(lit: Lit, env: dict[str, str]) -> str:
    return f"{lit.name}({', '.join(env.get(a, a) for a in lit.args)})"


# ---- why a goal does not follow -----------------------------------------------------------------
@dataclass(frozen=True)
class _View:
    """A grounding with the values of its derived atoms in one model."""

    g: Grounding
    program: Program
    values: dict[Key, bool]

    @staticmethod
    def of(g: Grounding, program: Program, model: z3.ModelRef) -> _View:
        return _View(g, program, {k: z3.is_true(model.eval(v, model_completion=True))
                                  for k, v in g.idb.items()})

    def holds(self, lit: Lit, env: dict[str, int]) -> bool:
        """A positive premise holds, or an exception is absent (a `naf` literal)."""
        args = tuple(env[a] for a in lit.args)
        if lit.kind is not Kind.DERIVED:
            return self.g.scene_atom(lit.name, args) is True
        value = self.values.get((lit.pred, args), False)
        return not value if lit.naf else value

    def names(self, env: dict[str, int]) -> dict[str, str]:
        return {v: self.g.names[i] for v, i in env.items()}


def explain(g: Grounding, program: Program, key: Key, model: z3.ModelRef
            ) -> tuple[Attempt, ...]:
    """For each clause concluding the goal's predicate, the binding closest to firing in the
    model (most premises holding, then most exceptions absent), and what fails there: one
    attempt per rule, the best over the rule's clauses (a body with `|` has several)."""
    view = _View.of(g, program, model)
    best: dict[str, _Trial] = {}  # per rule, over its clauses; rules in program order
    for clause in program.clauses:
        env0 = _unify(clause.head.args, key[1]) if clause.head.pred == key[0] else None
        if env0 is None:
            continue
        for trial in _trials(view, clause, env0):
            old = best.get(clause.rule_id)
            if old is None or _score(trial) > _score(old):
                best[clause.rule_id] = trial
    return tuple(_attempt(view, t) for t in best.values())


def _unify(params: tuple[str, ...], args: tuple[int, ...]) -> dict[str, int] | None:
    env: dict[str, int] = {}
    for p, a in zip(params, args):
        if env.setdefault(p, a) != a:
            return None
    return env


@dataclass(frozen=True)
class _Trial:
    """One binding of a clause, with each body literal's value in the model."""

    clause: Clause
    env: tuple[tuple[str, int], ...]
    values: tuple[bool, ...]  # per body literal: the premise holds / the exception is absent


def _trials(view: _View, clause: Clause, env0: dict[str, int]) -> Iterator[_Trial]:
    free = [v for v in clause.variables if v not in env0]
    combos = itertools.product(range(view.g.k), repeat=len(free))
    for values in itertools.islice(combos, MAX_BINDINGS):
        env = {**env0, **dict(zip(free, values))}
        yield _Trial(clause, tuple(env.items()),
                     tuple(view.holds(lit, env) for lit in clause.body))


def _score(t: _Trial) -> tuple[int, int]:
    premises = sum(ok for lit, ok in zip(t.clause.body, t.values) if not lit.naf)
    absent = sum(ok for lit, ok in zip(t.clause.body, t.values) if lit.naf)
    return premises, absent


def _attempt(view: _View, t: _Trial) -> Attempt:
    env = dict(t.env)
    names = view.names(env)
    holds, fails, blocked, defeated = [], [], [], []
    for lit, ok in zip(t.clause.body, t.values):
        if lit.naf:
            aux = view.program.auxiliary(lit.pred)
            if not ok and aux is not None and aux.defeater is not None:
                defeated.append(defeat_text(aux, tuple(names[a] for a in lit.args)))
            elif not ok:
                blocked.append(_witness(view, lit, env))
        elif ok:
            holds.append(_lit_text(lit, names))
        else:
            fails.append(f"{_lit_text(lit, names)} ({_why(view, lit, names)})")
    return Attempt(t.clause.rule_id, tuple(names.items()), tuple(holds), tuple(fails),
                   tuple(blocked), tuple(defeated))


def _why(view: _View, lit: Lit, names: dict[str, str]) -> str:
    if lit.kind is Kind.DERIVED:
        return "not derived"
    pred = view.g.vocab.predicates.get(lit.pred)
    if pred is not None and pred.sort_of is not None:
        entity = names[lit.args[0]]
        own = view.g.vocab.sorts[dict(view.g.scene.entities)[entity]].noun  # type: ignore[union-attr]
        return f"{entity} is a {own}"
    return "not reported"


def _witness(view: _View, lit: Lit, env: dict[str, int]) -> str:
    """The first disjunct of an exception that holds, with its local variables bound."""
    aux = view.program.auxiliary(lit.pred)
    if aux is None:
        return _lit_text(lit, view.names(env))
    outer = dict(zip(aux.args, (env[a] for a in lit.args)))
    for conj in aux.disjuncts:
        local = list(dict.fromkeys(a for b in conj for a in b.args if a not in outer))
        for values in itertools.product(range(view.g.k), repeat=len(local)):
            e = {**outer, **dict(zip(local, values))}
            if all(view.holds(b, e) for b in conj):
                return " & ".join(_lit_text(b, view.names(e)) for b in conj)
    return exception_text(view.program, lit, view.names(env))
