"""The lowering of IR rules to a stratified normal program (golsc_rules/ir/program.py)."""

from __future__ import annotations

import lowering_reference as reference
import pytest
from conftest import VOCAB_TEXT, raised

from golsc_rules.closure.generate import workload_rules, workload_vocabulary
from golsc_rules.errors import Span
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.program import Kind, Lit, auxiliary_name, clear_cache, lower
from golsc_rules.ir.rules import Citation, Rule, RuleLogic


def texts(corpus: Corpus) -> list[str]:
    return [plain(c) for c in lower(corpus.rules, corpus.vocabulary).clauses]


def plain(clause) -> str:
    return str(clause).split("  %")[0].rstrip(".")


def test_disjunctive_body_gives_one_clause_per_disjunct(corpus_of):
    c = corpus_of(("TT-001", "forall x. Stopped(x) & (TurningLeft(x) | EmergencyMode(x)) "
                   "-> must Stop(x)"))
    assert texts(c) == ["MustStop(x) :- Stopped(x), TurningLeft(x)",
                        "MustStop(x) :- Stopped(x), EmergencyMode(x)"]


def test_every_head_gets_its_clause(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) -> must Yield(x, y) & must Stop(x)"))
    assert texts(c) == ["MustYield(x, y) :- InPathOf(y, x)", "MustStop(x) :- InPathOf(y, x)"]


def test_explicit_negation_is_a_reported_false_literal(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x)"))
    program = lower(c.rules, c.vocabulary)
    lit = program.clauses[0].body[1]
    assert (lit.pred, lit.kind, lit.name, lit.naf) == ("CanSee", Kind.REPORTED_FALSE, "~CanSee",
                                                       False)
    assert program.inputs() == ("PathsCross", "~CanSee")


def test_implication_and_iff_in_a_body_go_through_nnf(corpus_of):
    c = corpus_of(("TT-001", "forall x. Stopped(x) & (TurningLeft(x) -> EmergencyMode(x)) "
                   "-> must Stop(x)"),
                  ("TT-002", "forall x. (Stopped(x) <-> TurningLeft(x)) -> must Proceed(x)"))
    assert texts(c) == [
        # EmergencyMode(vehicle) makes x a vehicle: the disjunct without it gets the guard
        "MustStop(x) :- Stopped(x), ~TurningLeft(x), Vehicle(x)",
        "MustStop(x) :- Stopped(x), EmergencyMode(x)",
        "MustProceed(x) :- Stopped(x), TurningLeft(x)",
        "MustProceed(x) :- ~Stopped(x), ~TurningLeft(x)"]


def test_negating_a_conclusion_through_an_implication_is_located():
    span = Span("t.rules", 3, 20, 3, 36)
    premise = F.Modal(F.Modality.MUST, F.Atom("Yield", ("x", "y")), span)
    body = F.And((F.Atom("Stopped", ("x",)), F.Implies(premise, F.Atom("Stopped", ("y",)))))
    rule = Rule("TT-001", "t", Citation("h"), RuleLogic(
        ("x", "y"), body, (F.Modal(F.Modality.MUST, F.Atom("Stop", ("x",))),)),
        (("x", "road_user"), ("y", "road_user")))
    diags = raised(lower, [rule])
    assert [d.code for d in diags] == ["V208"]
    assert diags[0].span == span
    assert "TT-001" in diags[0].message and diags[0].help


def test_a_negated_exists_is_an_error():
    body = F.Not(F.Exists("y", F.Atom("InPathOf", ("y", "x"))))
    rule = Rule("TT-001", "t", Citation("h"), RuleLogic(
        ("x",), body, (F.Modal(F.Modality.MUST, F.Atom("Stop", ("x",))),)), (("x", "road_user"),))
    assert [d.code for d in raised(lower, [rule])] == ["V208"]


def test_exists_in_a_body_is_a_clause_variable(corpus_of):
    c = corpus_of(("TT-001", "forall x. Stopped(x) & (exists y. InPathOf(y, x)) -> must Stop(x)"))
    assert texts(c) == ["MustStop(x) :- Stopped(x), InPathOf(y, x)"]


def test_shadowed_exists_is_renamed(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) -> must Yield(x, y) "
                   "unless exists y. PathsCross(y, x) & Stopped(y)"))
    aux = auxiliary_name("TT-001", 1)
    assert texts(c) == [f"MustYield(x, y) :- InPathOf(y, x), not {aux}(x)",
                        f"{aux}(x) :- PathsCross(y_1, x), Stopped(y_1)"]


def test_exception_disjuncts_are_grouped_by_their_variables(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) -> must Yield(x, y) "
                   "unless Stopped(x) | CanSee(y, x) | EmergencyMode(x)"))
    program = lower(c.rules, c.vocabulary)
    a1, a2 = auxiliary_name("TT-001", 1), auxiliary_name("TT-001", 2)
    assert a1 == "_unless_TT_001_1"
    # the rule's variables are (y, x): their order of first occurrence in the body
    assert texts(c) == [f"MustYield(x, y) :- InPathOf(y, x), not {a1}(x), not {a2}(y, x)",
                        f"{a1}(x) :- Stopped(x)", f"{a1}(x) :- EmergencyMode(x)",
                        f"{a2}(y, x) :- CanSee(y, x)"]
    assert [(a.name, a.rule_id, a.args, len(a.disjuncts)) for a in program.auxiliaries] == [
        (a1, "TT-001", ("x",), 2), (a2, "TT-001", ("y", "x"), 1)]
    assert all(lit.hidden for c_ in program.clauses for lit in c_.body if lit.naf)


def test_exceptions_over_conclusions_are_stratified(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) -> must Yield(x, y)"),
                  ("TT-002", "forall x. Stopped(x) -> may Proceed(x) "
                   "unless exists y. must Yield(x, y)"),
                  ("TT-003", "forall x. may Proceed(x) -> should Stop(x)"))
    program = lower(c.rules, c.vocabulary)
    aux = auxiliary_name("TT-002", 1)
    assert program.strata == (("MustYield", aux), ("MayProceed", "ShouldStop"))
    assert program.stratum_of("MayProceed") == 1 and program.stratum_of(aux) == 0
    order = [p for comp in program.components for p in comp]
    assert order.index("MustYield") < order.index(aux) < order.index("MayProceed") \
        < order.index("ShouldStop")


def test_cycle_through_an_exception_is_an_error(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. PathsCross(x, y) -> must Yield(x, y) "
                   "unless must Proceed(x)"),
                  ("TT-002", "forall x, y. must Yield(x, y) -> must Proceed(x)"))
    diags = raised(lower, c.rules, c.vocabulary)
    assert [d.code for d in diags] == ["R414"]
    assert "TT-001" in diags[0].message and diags[0].span is not None


def test_positive_recursion_is_one_component(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(x, y) -> must Yield(x, y)"),
                  ("TT-002", "forall x, y. must Yield(y, x) -> must Overtake(x, y)"),
                  ("TT-003", "forall x, y. must Overtake(y, x) -> must Yield(x, y)"))
    program = lower(c.rules, c.vocabulary)
    assert ("MustOvertake", "MustYield") in program.components
    assert len(program.strata) == 1


def test_a_variable_a_disjunct_leaves_unbound_gets_its_sort_guard(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. Stopped(x) & (TurningLeft(x) | InPathOf(y, x)) "
                   "-> must Yield(x, y)"))
    assert texts(c) == ["MustYield(x, y) :- Stopped(x), TurningLeft(x), RoadUser(y)",
                        "MustYield(x, y) :- Stopped(x), InPathOf(y, x)"]


def test_a_conclusion_narrowing_a_sort_gets_a_guard(corpus_of):
    vocab = VOCAB_TEXT.replace("action Proceed(road_user)", "action Proceed(vehicle)")
    c = corpus_of(("TT-001", "forall x. Stopped(x) -> must Proceed(x)"),
                  ("TT-002", "forall x. Vehicle(x) & Stopped(x) -> must Proceed(x)"), vocab=vocab)
    assert texts(c) == ["MustProceed(x) :- Stopped(x), Vehicle(x)",
                        "MustProceed(x) :- Vehicle(x), Stopped(x)"]


def test_lowering_is_deterministic_and_needs_no_vocabulary_for_bound_rules(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) & ~CanSee(x, y) -> must Yield(x, y) "
                   "unless Stopped(x) | (exists y. InPathOf(y, x) & Stopped(y))"))
    assert lower(c.rules, c.vocabulary) == lower(c.rules, c.vocabulary) == lower(c.rules)


def test_lower_accepts_ir_built_directly():
    logic = RuleLogic(("x",), F.Or((F.Atom("A", ("x",)), F.Not(F.Not(F.Atom("B", ("x",)))))),
                      (F.Modal(F.Modality.MUST, F.Atom("Go", ("x",))),),
                      F.Exists("x", F.Atom("C", ("x",))))
    rule = Rule("XX-001", "t", Citation("h"), logic, (("x", "thing"),))
    program = lower([rule])
    assert [plain(c) for c in program.clauses] == [
        "MustGo(x) :- A(x), not _unless_XX_001_1()",
        "MustGo(x) :- B(x), not _unless_XX_001_1()",
        "_unless_XX_001_1() :- C(x_1)"]
    assert program.clauses[0].body[1] == Lit("_unless_XX_001_1", (), Kind.DERIVED, True)


def test_bundled_corpus_lowers():
    corpus, diags = load_corpus()
    program = lower(corpus.rules, corpus.vocabulary)
    assert {c.rule_id for c in program.clauses} == {r.id for r in corpus.rules}
    assert len(program.strata) >= 2
    for clause in program.clauses:  # safety: head and `not` variables are bound
        bound = {a for lit in clause.body if not lit.naf for a in lit.args}
        assert set(clause.head.args) <= bound
        assert all(set(lit.args) <= bound for lit in clause.body if lit.naf)


# ---- the optimised lowering gives the reference program, exactly ----------------------------
def _everything(program) -> tuple:
    """The program with what `==` leaves out (spans) and the literals' fields spelled out."""
    def lit(x: Lit) -> tuple:
        return (x.pred, x.args, x.kind, x.naf, x.span)

    return (tuple((lit(c.head), tuple(map(lit, c.body)), c.rule_id, c.span)
                  for c in program.clauses),
            program.strata, program.components,
            tuple((a.name, a.rule_id, a.args, tuple(tuple(map(lit, d)) for d in a.disjuncts))
                  for a in program.auxiliaries))


def _same_as_reference(rules, vocab) -> None:
    """Lowered first (cache empty), then again (each rule's lowering from the cache)."""
    old = _everything(reference.lower(rules, vocab))
    clear_cache()
    first, cached = lower(rules, vocab), lower(rules, vocab)
    assert first == cached == reference.lower(rules, vocab)
    assert _everything(first) == old
    assert _everything(cached) == old


def test_lowering_the_corpus_gives_the_reference_program():
    corpus, _ = load_corpus()
    _same_as_reference(corpus.rules, corpus.vocabulary)
    _same_as_reference(corpus.rules, None)
    # a rule id used twice: the second one's auxiliaries get the next free numbers
    _same_as_reference(corpus.rules + corpus.rules[:20], corpus.vocabulary)
    # ... and the same rules in another order: other rules get cached names first
    _same_as_reference(corpus.rules[20:] + corpus.rules, corpus.vocabulary)


def test_a_cached_rule_whose_auxiliary_names_are_taken_is_lowered_again(corpus_of):
    text = "forall x, y. InPathOf(y, x) -> must Yield(x, y) unless Stopped(x) | CanSee(y, x)"
    a = corpus_of(("TT-001", text)).rules[0]
    b = corpus_of(("TT-001", text)).rules[0]  # another rule object with the same id
    clear_cache()
    alone = lower([b])
    both = lower([a, b])  # b's auxiliaries are numbered after a's
    assert [x.name for x in alone.auxiliaries] == [auxiliary_name("TT-001", n) for n in (1, 2)]
    assert [x.name for x in both.auxiliaries] == [auxiliary_name("TT-001", n) for n in (1, 2, 3, 4)]
    assert _everything(both) == _everything(reference.lower([a, b]))
    assert _everything(lower([b])) == _everything(alone)


def test_the_cache_forgets_a_rule_with_the_rule():
    import gc

    from golsc_rules.ir import program

    vocab = workload_vocabulary()
    clear_cache()
    rules = workload_rules(vocab, seed=3)
    lower(rules, vocab)
    assert len(program._CACHE) == len(rules)
    del rules
    gc.collect()
    assert not program._CACHE  # the rules are gone, and so are their entries


@pytest.mark.parametrize("seed,depth", [(0, 5), (0, 3), (1, 4), (2, 2)])
def test_lowering_generated_workloads_gives_the_reference_program(seed, depth):
    vocab = workload_vocabulary()
    _same_as_reference(workload_rules(vocab, seed=seed, depth=depth), vocab)


def test_lowering_twice_gives_equal_programs_with_the_same_spans():
    corpus, _ = load_corpus()
    first = lower(corpus.rules, corpus.vocabulary)
    assert _everything(lower(corpus.rules, corpus.vocabulary)) == _everything(first)


def test_lowering_errors_are_the_reference_errors(corpus_of):
    c = corpus_of(("TT-001", "forall x. Stopped(x) -> must Stop(x)"))
    bad = [Rule("TT-9", "t", Citation("Right-of-way and intersections > t"),
                RuleLogic(("x",), F.Not(F.Exists("y", F.Atom("InPathOf", ("y", "x")))),
                          (F.Modal(F.Modality.MUST, F.Atom("Stop", ("x",))),))),
           Rule("TT-8", "t", Citation("Right-of-way and intersections > t"),
                RuleLogic(("x", "y"), F.Atom("Stopped", ("x",)),
                          (F.Modal(F.Modality.MUST, F.Atom("Yield", ("x", "y"))),)))]
    for rules in ([*c.rules, *bad], bad[1:]):
        new, old = raised(lower, rules, None), raised(reference.lower, rules, None)
        assert [(d.code, d.message, d.span) for d in new] == \
            [(d.code, d.message, d.span) for d in old]


def test_lowering_the_same_rules_again_gives_the_same_program_object():
    corpus, _ = load_corpus()
    clear_cache()
    first = lower(corpus.rules, corpus.vocabulary)
    again = lower(corpus.rules, corpus.vocabulary)
    assert again is first
    assert lower(corpus.rules[1:], corpus.vocabulary) is not first  # other rules, other program
    clear_cache()
    fresh = lower(corpus.rules, corpus.vocabulary)
    assert fresh is not first and _everything(fresh) == _everything(first)
