"""Hypotheses from the lowered rules: one local language and one antecedent per rule.

A hypothesis is "rule r fires with its subject x = e" (probability-model.md section 9, the
per-subject choice), scored in the local language of r (section 1). The antecedent of r over
the slots is the disjunction of its clauses, each clause's body with its `unless` exceptions
negated (activation = premises hold and no exception does). The subject is the first argument
of the clause's head; the clause's other variable, if any, is x2. An exception disjunct over a
variable that is neither (``exists z. Directs(z, x)``) takes x2 when the clause leaves x2 free,
and is left out of the probability model otherwise (`RuleModel.dropped` counts them):
deduction, not this model, decides whether the exception holds.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property

from golsc_rules.inductive.language import Cube, Language, Term
from golsc_rules.ir.program import Clause, Kind, Lit, Program, is_auxiliary
from golsc_rules.ir.vocabulary import Vocabulary

#: Safety weights of duties by modality prefix, for the distortion objective [choice]:
#: stop and yield duties above other obligations, obligations above advice and permission.
SAFETY_WEIGHTS: tuple[tuple[str, float], ...] = (
    ("MustStop", 4.0), ("MustYield", 4.0), ("MustNot", 3.0), ("Must", 2.0),
    ("Should", 1.0), ("May", 0.5))


@dataclass(frozen=True)
class RuleModel:
    """One rule as the probability engine sees it."""

    rule_id: str
    heads: tuple[str, ...]  # the duties the rule concludes (modal predicate names)
    language: Language
    terms: tuple[Term, ...]
    subject_sort: str
    weight: float
    dropped: int  # exception disjuncts outside the pair language
    #: every clause concludes a duty about its x1 and x2 (``MustYield(x, y)``): its decisions
    #: are pairs, and a hypothesis can be one duty atom (`Options.granularity` "duty")
    pair_head: bool = False

    @cached_property
    def predicates(self) -> frozenset[str]:
        return frozenset(p for p, _ in self.language.slots)

    @cached_property
    def sorted_predicates(self) -> tuple[str, ...]:
        return tuple(sorted(self.predicates))

    @cached_property
    def body_predicates(self) -> frozenset[str]:
        """The predicates of the premises (exceptions left out)."""
        return frozenset(self.language.slots[s][0] for t in self.terms for s, _ in t.body)

    @cached_property
    def used_mask(self) -> int:
        """`slots_used` as a bit mask."""
        return sum(1 << s for s in self.slots_used)

    @cached_property
    def exception_slots(self) -> frozenset[int]:
        """The slots that only the exceptions mention (no premise of any clause)."""
        premises = {s for t in self.terms for s, _ in t.body}
        return frozenset(s for t in self.terms for c in t.exceptions for s, _ in c
                         if s not in premises)

    @cached_property
    def slots_used(self) -> frozenset[int]:
        """The slots the antecedent mentions."""
        return frozenset(s for t in self.terms for c in (t.body, *t.exceptions) for s, _ in c)


def duty_weight(pred: str) -> float:
    """The safety weight of a duty predicate (`SAFETY_WEIGHTS`)."""
    return next((w for prefix, w in SAFETY_WEIGHTS if pred.startswith(prefix)), 1.0)


def rule_models(program: Program, vocab: Vocabulary) -> tuple[RuleModel, ...]:
    """A `RuleModel` for every rule of the program, in the program's clause order."""
    by_rule: dict[str, list[Clause]] = {}
    for c in program.clauses:
        if not is_auxiliary(c.head.pred):
            by_rule.setdefault(c.rule_id, []).append(c)
    return tuple(_rule_model(rid, clauses, program, vocab) for rid, clauses in by_rule.items())


def _rule_model(rule_id: str, clauses: list[Clause], program: Program, vocab: Vocabulary
                ) -> RuleModel:
    mapped: list[tuple[list[tuple[Lit, tuple[int, ...]]], list[list[tuple[Lit, tuple[int, ...]]]]]] = []
    dropped = 0
    for c in clauses:
        pos = _positions(c)
        body = [(lit, tuple(pos[a] for a in lit.args)) for lit in c.body if not lit.naf]
        excs, lost = _exceptions(c, pos, program)
        dropped += lost
        mapped.append((body, excs))
    pair = any(2 in p for body, excs in mapped for _, p in body + [x for e in excs for x in e])
    arity = {lit.pred: len(lit.args) for body, excs in mapped
             for lit, _ in body + [x for e in excs for x in e]}
    used = frozenset((lit.pred, p) for body, excs in mapped
                     for lit, p in body + [x for e in excs for x in e])
    lang = Language.of(arity, pair, used)
    terms = []
    for body, excs in mapped:
        cube = _cube(lang, body)
        if cube is None:
            continue
        exc = tuple(e for e in (_cube(lang, x) for x in excs) if e is not None)
        terms.append(Term(cube, tuple(dict.fromkeys(exc))))
    heads = tuple(dict.fromkeys(c.head.pred for c in clauses))
    subject = vocab.predicates[_action(heads[0], vocab)].sorts[0] \
        if _action(heads[0], vocab) in vocab.predicates else "road_user"
    pair_head = lang.pair and all(
        len(c.head.args) == 2 and c.head.args[0] != c.head.args[1]
        and _positions(c).get(c.head.args[1]) == 2 for c in clauses)
    return RuleModel(rule_id, heads, lang, tuple(dict.fromkeys(terms)), subject,
                     max(duty_weight(h) for h in heads), dropped, pair_head)


def _action(modal_pred: str, vocab: Vocabulary) -> str:
    split = vocab.split_modal_name(modal_pred)
    return split[1] if split else modal_pred


def _positions(c: Clause) -> dict[str, int]:
    """x1 for the head's first argument, x2 for the clause's other variable."""
    pos = {c.head.args[0]: 1} if c.head.args else {}
    for v in c.variables:
        if v not in pos:
            pos[v] = 2
    return pos


def _exceptions(c: Clause, pos: dict[str, int], program: Program
                ) -> tuple[list[list[tuple[Lit, tuple[int, ...]]]], int]:
    out: list[list[tuple[Lit, tuple[int, ...]]]] = []
    lost = 0
    x2_free = 2 not in pos.values()
    for naf in (lit for lit in c.body if lit.naf):
        aux = program.auxiliary(naf.pred)
        if aux is None:
            continue
        env = {formal: pos[actual] for formal, actual in zip(aux.args, naf.args)}
        for whole in aux.disjuncts:
            # a priority's defeat holds where the higher rule fires: its own exceptions (`not`
            # literals) are outside the pair language, so its body stands for it
            conj = tuple(lit for lit in whole if not lit.naf)
            local = list(dict.fromkeys(a for lit in conj for a in lit.args if a not in env))
            if len(local) > 1 or (local and not x2_free):
                lost += 1
                continue
            e = {**env, **{v: 2 for v in local}}
            out.append([(lit, tuple(e[a] for a in lit.args)) for lit in conj])
    return out, lost


def _cube(lang: Language, lits: list[tuple[Lit, tuple[int, ...]]]) -> Cube | None:
    """The conjunction as a cube; None when it is contradictory (P and ~P)."""
    out: dict[int, bool] = {}
    for lit, pos in lits:
        s = lang.index.get((lit.pred, pos))
        if s is None:  # a pattern the language lacks (cannot happen for a mapped literal)
            return None
        v = lit.kind is not Kind.REPORTED_FALSE
        if out.setdefault(s, v) != v:
            return None
    return tuple(sorted(out.items()))


def subject_entities(model: RuleModel, sorts: Mapping[str, str], vocab: Vocabulary
                     ) -> tuple[str, ...]:
    """The entities a hypothesis of the rule can be about: those of the subject's sort that
    some clause's sort guards on x1 (``Vehicle(x1)``) do not rule out."""
    by_pred = {vocab.sort_predicate(s): s for s in vocab.sorts}
    guards = [[by_pred[model.language.slots[i][0]] for i, v in t.body
               if v and model.language.slots[i][1] == (1,) and model.language.slots[i][0] in by_pred]
              for t in model.terms]
    return tuple(e for e, s in sorts.items() if vocab.is_subsort(s, model.subject_sort)
                 and any(all(vocab.compatible(s, g) for g in gs) for gs in guards))
