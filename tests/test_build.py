"""The IR builder: the checked logic of a rule, and every Q3xx / V20x / R41x code with its location."""

from __future__ import annotations

import pytest

from conftest import codes_at, english_logic, fol_logic
from golsc_rules.errors import Severity
from golsc_rules.ir import formula as F
from golsc_rules.ir.formula import Modality
from golsc_rules.lint.runner import lint
from golsc_rules.render.english import rule_sentence

A = F.Atom


def must(pred: str, *args: str) -> F.Modal:
    return F.Modal(Modality.MUST, A(pred, args))


# ---- the IR of good rules ---------------------------------------------------------------------
def test_logic_of_a_simple_rule(vocab):
    logic, sorts, diags = fol_logic(
        "forall x, y. Vehicle(x) & InPathOf(y, x) -> must Yield(x, y)", vocab)
    assert diags == []
    assert logic.variables == ("x", "y")
    assert logic.body == F.And((A("Vehicle", ("x",)), A("InPathOf", ("y", "x"))))
    assert logic.heads == (must("Yield", "x", "y"),)
    assert logic.unless is None
    assert logic.modalities == (Modality.MUST,)
    assert dict(sorts) == {"x": "vehicle", "y": "road_user"}


def test_variables_follow_the_body_not_the_prefix(vocab):
    a, _, _ = fol_logic("forall y, x. InPathOf(x, y) -> must Yield(y, x)", vocab)
    b, _, _ = fol_logic("forall x, y. InPathOf(x, y) -> must Yield(y, x)", vocab)
    assert a == b and a.variables == ("x", "y")


def test_conjunctions_and_disjunctions_are_flattened(vocab):
    a, _, _ = fol_logic("forall x. (Stopped(x) & (TurningLeft(x) & Vehicle(x))) | "
                        "(EmergencyMode(x) | Stopped(x)) -> must Stop(x)", vocab)
    assert a.body == F.Or((F.And((A("Stopped", ("x",)), A("TurningLeft", ("x",)),
                                  A("Vehicle", ("x",)))),
                           A("EmergencyMode", ("x",)), A("Stopped", ("x",))))


def test_several_heads_and_modalities(vocab):
    logic, _, diags = fol_logic("forall x, y. InPathOf(y, x) -> must not Overtake(x, y) & "
                                "should Stop(x) & may Yield(x, y) & must Stop(x)", vocab)
    assert diags == []
    assert [h.modality for h in logic.heads] == [Modality.MUST_NOT, Modality.SHOULD, Modality.MAY,
                                                 Modality.MUST]
    assert logic.modalities == (Modality.MUST_NOT, Modality.SHOULD, Modality.MAY, Modality.MUST)


def test_exists_implies_and_iff_in_the_body(vocab):
    logic, _, diags = fol_logic(
        "forall x. (exists y. InPathOf(y, x) & ~CanSee(x, y)) & (Stopped(x) -> TurningLeft(x))"
        " & (Vehicle(x) <-> EmergencyMode(x)) -> must Stop(x)", vocab)
    assert diags == []
    assert logic.variables == ("x",)
    assert logic.body == F.And((
        F.Exists("y", F.And((A("InPathOf", ("y", "x")), F.Not(A("CanSee", ("x", "y")))))),
        F.Implies(A("Stopped", ("x",)), A("TurningLeft", ("x",))),
        F.Iff(A("Vehicle", ("x",)), A("EmergencyMode", ("x",)))))


def test_modal_atoms_in_the_body_and_the_exception(vocab):
    logic, _, diags = fol_logic(
        "forall x, y. must Yield(y, x) & InPathOf(x, y) -> must Proceed(x) unless must Stop(x)",
        vocab)
    assert diags == []
    assert logic.body.args[0] == must("Yield", "y", "x")
    assert logic.unless == must("Stop", "x")


def test_sorts_are_narrowed_by_the_body(vocab):
    _, sorts, _ = fol_logic("forall x, y. RoadUser(x) & EmergencyVehicle(x) & At(y, x) & "
                            "Intersection(x) -> must Stop(y)", vocab)
    assert sorts == ()  # x cannot be an emergency vehicle and an intersection (V203)
    _, sorts, diags = fol_logic("forall x, y. RoadUser(x) & EmergencyVehicle(x) & At(x, y) & "
                                "Intersection(y) -> must Stop(x)", vocab)
    assert diags == [] and dict(sorts) == {"x": "emergency_vehicle", "y": "intersection"}


def test_the_exception_does_not_narrow_the_sorts(vocab):
    """The rule applies to every x the body allows; the exception only removes some."""
    _, sorts, diags = fol_logic("forall x, y. PathsCross(x, y) -> must Stop(x) "
                                "unless EmergencyVehicle(x) & EmergencyMode(x)", vocab)
    assert diags == [] and dict(sorts) == {"x": "road_user", "y": "road_user"}


def test_english_and_fol_build_the_same_logic(vocab, english):
    fol, fs, _ = fol_logic("forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) "
                           "-> must Yield(x, y)", vocab)
    eng, es, diags = english_logic("If x is a vehicle and a pedestrian y is in the path of x, "
                                   "then x must yield to y.", vocab, english)
    assert diags == [] and eng == fol and es == fs


# ---- diagnostics with their exact locations ---------------------------------------------------
CASES = [
    # Q301: a free variable (reported once, at its first use)
    ("forall x. Vehicle(x) & InPathOf(y, x) -> must Yield(x, y)", {("Q301", 1, 33)}),
    # Q302: a head variable that no condition binds (at the head)
    ("forall x, y. Vehicle(x) -> must Yield(x, y)", {("Q302", 1, 28)}),
    ("forall x. (exists y. Stopped(y)) & Stopped(x) -> must Stop(x) & must Yield(x, y)",
     {("Q301", 1, 79), ("Q302", 1, 65)}),
    # Q303: quantified, never used (a warning)
    ("forall x, y. Vehicle(x) -> must Stop(x)", {("Q303", 1, 11)}),
    # Q304: three variables, reported at the third
    ("forall x, y, z. InPathOf(x, y) & InPathOf(y, z) -> must Stop(x)", {("Q304", 1, 14)}),
    ("forall x, y. InPathOf(x, y) & (exists z. CanSee(z, y)) -> must Stop(x)",
     {("Q304", 1, 39)}),
    # Q305: quantified twice
    ("forall x, x. Vehicle(x) -> must Stop(x)", {("Q305", 1, 11)}),
    # Q306: a variable of the exception that the body does not bind
    ("forall x, y. Vehicle(x) -> must Stop(x) unless InPathOf(y, x)", {("Q306", 1, 48)}),
    ("forall x. Vehicle(x) -> must Stop(x) unless InPathOf(y, x)",
     {("Q301", 1, 54), ("Q306", 1, 45)}),
    # V201: unknown predicate (at the name)
    ("forall x, y. Vehicle(x) & InPathOff(y, x) -> must Yield(x, y)", {("V201", 1, 27)}),
    ("forall x. Vehicle(x) -> must Stp(x)", {("V201", 1, 30)}),
    # V202: arity
    ("forall x, y. Vehicle(x, y) & InPathOf(y, x) -> must Yield(x, y)", {("V202", 1, 14)}),
    ("forall x, y. InPathOf(y, x) -> must Yield(x)", {("V202", 1, 37)}),
    # V203: sorts that no entity has together (at the second atom)
    ("forall x. Vehicle(x) & Pedestrian(x) -> must Stop(x)", {("V203", 1, 24)}),
    ("forall x, y. At(x, y) & InPathOf(y, x) -> must Stop(x)", {("V203", 1, 25)}),
    ("forall x. EmergencyMode(x) & Pedestrian(x) -> must Stop(x)", {("V203", 1, 30)}),
    ("forall x, y. At(x, y) -> must Yield(x, y)", {("V203", 1, 31)}),
    ("forall x. Vehicle(x) -> must Stop(x) unless Pedestrian(x)", {("V203", 1, 45)}),
    ("forall x. Vehicle(x) & ~Pedestrian(x) -> must Stop(x)", {("V203", 1, 25)}),
    # V204: an observable concluded
    ("forall x. Vehicle(x) -> Stopped(x)", {("V204", 1, 25)}),
    ("forall x. Vehicle(x) -> must Stopped(x)", {("V204", 1, 25)}),
    # V207: an action without a modality
    ("forall x. Vehicle(x) -> Stop(x)", {("V207", 1, 25)}),
    # V208: only observable atoms may be negated
    ("forall x. Vehicle(x) & ~must Stop(x) -> must Stop(x)", {("V208", 1, 24)}),
    ("forall x. Vehicle(x) & ~Stop(x) -> must Stop(x)", {("V208", 1, 24)}),
    ("forall x. ~(Vehicle(x) & Stopped(x)) -> must Stop(x)", {("V208", 1, 11)}),
    # R410: not an implication; `forall` inside; a head that is not modal atoms joined by &
    ("forall x. Vehicle(x) & must Stop(x)", {("R410", 1, 11)}),
    ("forall x. Vehicle(x) & (forall y. InPathOf(y, x)) -> must Stop(x)", {("R410", 1, 25)}),
    ("forall x. Vehicle(x) -> must Stop(x) | must Proceed(x)", {("R410", 1, 25)}),
    ("forall x. Vehicle(x) -> ~must Stop(x)", {("R410", 1, 25)}),
    ("forall x. Vehicle(x) -> Stopped(x) -> must Stop(x)", {("R410", 1, 25)}),
]


@pytest.mark.parametrize("text,expected", CASES)
def test_diagnostics_and_locations(vocab, text, expected):
    logic, _, diags = fol_logic(text, vocab)
    assert codes_at(diags) == expected
    errors = [d for d in diags if d.severity == Severity.ERROR]
    assert (logic is None) == bool(errors)
    for d in diags:
        assert d.help and d.span is not None and d.span.path == "t.rules"


def test_q303_is_a_warning_and_keeps_the_rule(vocab):
    logic, _, (d,) = fol_logic("forall x, y. Vehicle(x) -> must Stop(x)", vocab)
    assert d.severity == Severity.WARNING
    assert logic is not None and logic.variables == ("x", "y")


def test_messages(vocab):
    def message(text):
        return fol_logic(text, vocab)[2][0]

    d = message("forall x. Vehicle(x) & Pedestrian(x) -> must Stop(x)")
    assert d.message == "'x' must be a pedestrian here, but it is a vehicle at 1:11"
    d = message("forall x, y. Vehicle(x) & InPathOff(y, x) -> must Yield(x, y)")
    assert d.message == "unknown predicate 'InPathOff'" and d.help == "did you mean 'InPathOf'?"
    d = message("forall x, y, z. InPathOf(x, y) & InPathOf(y, z) -> must Stop(x)")
    assert d.message.startswith("the rule uses 3 variables (x, y, z)")
    d = message("forall x, y. Vehicle(x) -> must Yield(x, y)")
    assert d.message == "'y' occurs in the conclusion but not in the body"


def test_the_location_of_a_multi_line_formula(vocab):
    _, _, diags = fol_logic("forall x, y. Vehicle(x)\n    & Pedestrian(x)\n    -> must Yield(x, y)",
                            vocab)
    assert codes_at(diags) == {("V203", 2, 7), ("Q302", 3, 8)}


# ---- English: the same checks, implicit quantification ----------------------------------------
@pytest.mark.parametrize("text,expected", [
    ("If x is a vehicle, then x must yield to y.", {("Q302", 1, 25)}),
    ("If there is some x such that (x is stopped), then x must stop.", {("Q302", 1, 51)}),
    ("If x is stopped and y is in the path of x, then z must stop.",
     {("Q302", 1, 49), ("Q304", 1, 49)}),
    ("If x is a vehicle, then x must stop, unless y is stopped.", {("Q306", 1, 45)}),
    ("If a pedestrian x is using its siren, then x must stop.", {("V203", 1, 4)}),
    ("If x is stopped and it is not the case that x must stop, then x must stop.",
     {("V208", 1, 21)}),
])
def test_english_diagnostics(vocab, english, text, expected):
    _, _, diags = english_logic(text, vocab, english)
    assert codes_at(diags) == expected


def test_an_inner_exists_may_reuse_an_outer_name(vocab, english):
    """The two-variable idiom: `exists x` inside `forall x` shadows the outer x."""
    fol, _, diags = fol_logic("forall x. Vehicle(x) & (exists x. Stopped(x)) -> must Stop(x)",
                              vocab)
    assert diags == []
    assert fol.body == F.And((A("Vehicle", ("x",)), F.Exists("x", A("Stopped", ("x",)))))
    eng, _, diags = english_logic("If x is a vehicle and there is some x such that (x is "
                                  "stopped), then x must stop.", vocab, english)
    assert diags == [] and eng == fol


def test_english_exists(vocab, english):
    logic, _, diags = english_logic("If x is a vehicle and there is some y such that (y is in "
                                    "the path of x), then x must stop.", vocab, english)
    assert diags == []
    assert logic.variables == ("x",)
    assert logic.body == F.And((A("Vehicle", ("x",)), F.Exists("y", A("InPathOf", ("y", "x")))))


# ---- whole rules: R406, R412, forms and citations ---------------------------------------------
H = 'rule TS-001 "t"\n  handbook "Pedestrians and crosswalks > X"\n'


def test_r406_english_and_fol_disagree(load):
    corpus, diags = load(H + "  fol forall x. Vehicle(x) -> must Stop(x)\n"
                             '  english "If x is a vehicle, then x must proceed."\n')
    assert codes_at(diags) == {("R406", 4, 11)}
    assert "TS-001" in diags[0].message and "show TS-001 --as english" in diags[0].help
    assert [r.id for r in corpus.rules] == ["TS-001"]  # the FOL form is the reference
    assert corpus.rules[0].logic.heads == (must("Stop", "x"),)


def test_r406_an_exception_missing_in_english(load):
    _, diags = load(H + "  fol forall x. Vehicle(x) -> must Stop(x) unless Stopped(x)\n"
                        '  english "If x is a vehicle, then x must stop."\n')
    assert codes_at(diags) == {("R406", 4, 11)}


def test_both_forms_agree(load):
    corpus, diags = load(H + "  fol forall x. Vehicle(x) -> must Stop(x) unless Stopped(x)\n"
                             '  english "If x is a vehicle, then x must stop, unless x is '
                             'stopped."\n')
    assert diags == []
    assert corpus.rules[0].forms == ("fol", "english")


def test_english_only_rule(load):
    corpus, diags = load(H + '  english "If x is a vehicle,\n     then x must stop."\n')
    assert diags == []
    (r,) = corpus.rules
    assert r.forms == ("english",) and r.logic.heads == (must("Stop", "x"),)


def test_english_errors_are_located_in_the_file(load):
    _, diags = load(H + '  english "If x is a vehicle,\n     then x must stopp."\n')
    assert codes_at(diags) == {("E100", 4, 22)}


def test_q303_is_reported_once_for_both_forms(load):
    _, diags = load(H + "  fol forall x, y. Vehicle(x) -> must Stop(x)\n"
                        '  english "If x is a vehicle, then x must stop."\n')
    assert [d.code for d in diags] == ["Q303", "R406"]


def test_r412_no_formula(load):
    corpus, diags = load(H + '  note "nothing"\n')
    assert codes_at(diags) == {("R412", 1, 6)}
    assert corpus.rules == ()


def test_citation_fields(load):
    corpus, diags = load(H + '  statute "CVC 21950(a)"\n  statute "CVC 21951"\n  source "H24"\n'
                             '  note "n"\n  fol forall x. Vehicle(x) -> must Stop(x)\n')
    assert diags == []
    (r,) = corpus.rules
    assert (r.citation.handbook, r.citation.statutes, r.citation.source, r.citation.note) == (
        "Pedestrians and crosswalks > X", ("CVC 21950(a)", "CVC 21951"), "H24", "n")
    assert r.section == "Pedestrians and crosswalks"
    assert (r.span.line, r.span.col) == (1, 1) and r.title == "t"


# ---- R413 (no English form) and R414 (unstratified exceptions) --------------------------------
def test_english_renders_implications_and_equivalences(vocab, english):
    logic, _, diags = fol_logic("forall x. (Stopped(x) -> TurningLeft(x)) & (Vehicle(x) <-> "
                                "EmergencyMode(x)) -> must Stop(x)", vocab)
    assert diags == []
    sentence = rule_sentence(vocab, logic)
    assert sentence == ("If (if x is stopped then x is turning left) and (x is a vehicle if and "
                        "only if x is using its siren), then x must stop.")
    assert english_logic(sentence, vocab, english)[0] == logic


@pytest.mark.parametrize("text,col", [
    ("forall x. (must Stop(x) -> Stopped(x)) -> must Proceed(x)", 12),
    ("forall x. (Stopped(x) <-> may Stop(x)) -> must Proceed(x)", 27),
])
def test_v208_conclusions_read_negated(vocab, text, col):
    """The premise of '->' and the sides of '<->' are read negated: no conclusions there."""
    _, _, diags = fol_logic(text, vocab)
    assert codes_at(diags) == {("V208", 1, col)}
    assert "is read negated" in diags[0].message


def test_r414_unstratified_exception(make_corpus):
    root = make_corpus(
        'rule TS-001 "a"\n  handbook "Pedestrians and crosswalks > X"\n'
        "  fol forall x. Vehicle(x) -> must Stop(x) unless must Proceed(x)\n"
        'rule TS-002 "b"\n  handbook "Pedestrians and crosswalks > X"\n'
        "  fol forall x. must Stop(x) -> must Proceed(x)\n")
    result = lint([root], select=["R414"])
    assert {d.code for d in result.diagnostics} == {"R414"}
    assert all(d.span is not None and d.span.line in (1, 3, 4, 6) for d in result.diagnostics)


def test_a_stratified_exception_is_fine(make_corpus):
    root = make_corpus(
        'rule TS-001 "a"\n  handbook "Pedestrians and crosswalks > X"\n'
        "  fol forall x. Vehicle(x) -> must Stop(x) unless must Proceed(x)\n"
        'rule TS-002 "b"\n  handbook "Pedestrians and crosswalks > X"\n'
        "  fol forall x. EmergencyMode(x) -> must Proceed(x)\n")
    assert lint([root], select=["R414"]).diagnostics == ()


def test_a_misspelt_modal_name_gets_a_modal_suggestion(vocab):
    """`MustYeld` is `Must` + a misspelt action: the hint is `MustYield`, not the bare action."""
    assert vocab.suggest("MustYeld") == "MustYield"
    assert vocab.suggest("MustNotYeld") == "MustNotYield"
    assert vocab.suggest("InPathOff") == "InPathOf"
    _, _, diags = fol_logic("forall x, y. MustYeld(x, y) -> must Stop(x)", vocab)
    assert [(d.code, d.help) for d in diags] == [("V201", "did you mean 'MustYield'?")]
