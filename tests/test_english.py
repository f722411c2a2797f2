"""The structured-English front end: rule sentences and fact sentences, generated from templates."""

from __future__ import annotations

import pytest

from conftest import english_logic, fol_logic, raised
from golsc_rules.ir import formula as F
from golsc_rules.ir.facts import from_english
from golsc_rules.ir.formula import Modality
from golsc_rules.syntax import ast
from golsc_rules.syntax.english import grammar_text, parse_english_facts, parse_english_rule
from golsc_rules.syntax.source import Source

A = F.Atom


def same(vocab, english, sentence: str, fol: str) -> None:
    """The sentence and the FOL formula build the same IR, without diagnostics."""
    e, _, ed = english_logic(sentence, vocab, english)
    f, _, fd = fol_logic(fol, vocab)
    assert ed == [] and fd == [], (ed, fd)
    assert e == f


# ---- rule sentences ---------------------------------------------------------------------------
@pytest.mark.parametrize("sentence,fol", [
    ("If x is stopped, then x must stop.", "forall x. Stopped(x) -> must Stop(x)"),
    ("if x is stopped, then x must stop.", "forall x. Stopped(x) -> must Stop(x)"),
    ("If y is in the path of x, then x must yield to y.",
     "forall x, y. InPathOf(y, x) -> must Yield(x, y)"),
    ("If the paths of x and y cross, then x must not overtake y.",
     "forall x, y. PathsCross(x, y) -> must not Overtake(x, y)"),
    ("If x is stopped, then x may proceed.", "forall x. Stopped(x) -> may Proceed(x)"),
    ("If x is stopped, then x should proceed.", "forall x. Stopped(x) -> should Proceed(x)"),
    ("If x is stopped, then x must stop and x may proceed.",
     "forall x. Stopped(x) -> must Stop(x) & may Proceed(x)"),
    ("If x is at y and y is an intersection, then x must stop.",
     "forall x, y. At(x, y) & Intersection(y) -> must Stop(x)"),
    ("If x is a road user, then x must stop.", "forall x. RoadUser(x) -> must Stop(x)"),
])
def test_simple_sentences(vocab, english, sentence, fol):
    same(vocab, english, sentence, fol)


@pytest.mark.parametrize("sentence,fol", [
    ("If a pedestrian y is in the path of x, then x must yield to y.",
     "forall x, y. Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)"),
    ("If an emergency vehicle x is using its siren and x is in the path of y, then y must yield "
     "to x, unless y is stopped.",
     "forall x, y. EmergencyVehicle(x) & EmergencyMode(x) & InPathOf(x, y) -> must Yield(y, x) "
     "unless Stopped(y)"),
    ("If a vehicle x is a road user, then x must stop.",
     "forall x. Vehicle(x) & RoadUser(x) -> must Stop(x)"),
    ("If a vehicle x must yield to y, then x must stop.",
     "forall x, y. Vehicle(x) & must Yield(x, y) -> must Stop(x)"),
    ("If x is stopped and a vehicle x is turning left, then x must stop.",
     "forall x. Stopped(x) & Vehicle(x) & TurningLeft(x) -> must Stop(x)"),
])
def test_intro_phrases(vocab, english, sentence, fol):
    same(vocab, english, sentence, fol)


def test_intro_phrase_spans(vocab, english):
    text = "If a pedestrian y is in the path of x, then x must yield to y."
    rf = parse_english_rule(english, vocab, Source.of("t", text), 0, len(text))
    cond = rf.formula.left
    assert isinstance(cond, ast.AAnd)
    sort_atom, atom = cond.args
    assert sort_atom.name == "Pedestrian"
    assert text[sort_atom.span.start:sort_atom.span.end] == "a pedestrian y"
    assert atom.name == "InPathOf" and [n.text for n in atom.args] == ["y", "x"]
    assert text[atom.span.start:atom.span.end] == "a pedestrian y is in the path of x"
    assert rf.implicit_forall


@pytest.mark.parametrize("sentence,fol", [
    ("If it is not the case that x can see y, then x must stop.",
     "forall x, y. ~CanSee(x, y) -> must Stop(x)"),
    ("If x is stopped and it is not the case that x is a vehicle, then x must stop.",
     "forall x. Stopped(x) & ~Vehicle(x) -> must Stop(x)"),
    ("If it is not the case that the paths of x and y cross, then x may overtake y.",
     "forall x, y. ~PathsCross(x, y) -> may Overtake(x, y)"),
])
def test_negation(vocab, english, sentence, fol):
    same(vocab, english, sentence, fol)


@pytest.mark.parametrize("sentence,fol", [
    ("If x is stopped and x is turning left or y is stopped, then x must yield to y.",
     "forall x, y. Stopped(x) & TurningLeft(x) | Stopped(y) -> must Yield(x, y)"),
    ("If x is stopped and (x is turning left or y is stopped), then x must yield to y.",
     "forall x, y. Stopped(x) & (TurningLeft(x) | Stopped(y)) -> must Yield(x, y)"),
    ("If (x is stopped or x is turning left) and (y is stopped or y is in the path of x), "
     "then x must yield to y.",
     "forall x, y. (Stopped(x) | TurningLeft(x)) & (Stopped(y) | InPathOf(y, x)) "
     "-> must Yield(x, y)"),
    ("If ((x is stopped)), then x must stop.", "forall x. Stopped(x) -> must Stop(x)"),
])
def test_and_binds_tighter_than_or_and_parentheses_group(vocab, english, sentence, fol):
    same(vocab, english, sentence, fol)


@pytest.mark.parametrize("sentence,fol", [
    ("If x is stopped and there is some y such that (y is in the path of x), then x must stop.",
     "forall x. Stopped(x) & (exists y. InPathOf(y, x)) -> must Stop(x)"),
    ("If there is some y such that (y is in the path of x and it is not the case that x can see "
     "y), then x must stop.",
     "forall x. (exists y. InPathOf(y, x) & ~CanSee(x, y)) -> must Stop(x)"),
    ("If x is stopped, then x must proceed, unless there is some y such that (a pedestrian y is "
     "in the path of x or y is stopped).",
     "forall x. Stopped(x) -> must Proceed(x) unless exists y. Pedestrian(y) & InPathOf(y, x) "
     "| Stopped(y)"),
])
def test_there_is_some(vocab, english, sentence, fol):
    same(vocab, english, sentence, fol)


def test_unless_with_a_disjunction(vocab, english):
    same(vocab, english, "If x is stopped, then x must stop, unless x is turning left or an "
                         "emergency vehicle x is using its siren.",
         "forall x. Stopped(x) -> must Stop(x) unless TurningLeft(x) | EmergencyVehicle(x) & "
         "EmergencyMode(x)")


def test_whitespace_and_line_breaks(vocab, english):
    same(vocab, english, "If   y is in the path\n   of x,\n then x must\tyield to y.",
         "forall x, y. InPathOf(y, x) -> must Yield(x, y)")


def test_variables_are_universal_in_order_of_first_use(vocab, english):
    logic, sorts, _ = english_logic("If y is in the path of x, then x must yield to y.", vocab,
                                    english)
    assert logic.variables == ("y", "x")
    assert logic.heads == (F.Modal(Modality.MUST, A("Yield", ("x", "y"))),)
    assert dict(sorts) == {"x": "road_user", "y": "road_user"}


# ---- errors -----------------------------------------------------------------------------------
@pytest.mark.parametrize("sentence,col,needle", [
    ("If x is stopped, then x must stopp.", 34, "unexpected 'p'"),
    ("If x is stopped then x must stop.", 17, "unexpected 'then'"),
    ("If x is stopped, then x must stop", 34, "unexpected end of input"),
    ("If x is a giraffe, then x must stop.", 11, "unexpected 'giraffe'"),
    ("If x is stopped, then x is stopped.", 25, "unexpected 'is'"),
    ("If x must not be stopped, then x must stop.", 15, "unexpected 'be'"),
    ("If there is some y such that y is stopped, then x must stop.", 30, "unexpected 'y'"),
])
def test_syntax_errors_are_located(vocab, english, sentence, col, needle):
    src = Source.of("t", sentence)
    (d,) = raised(parse_english_rule, english, vocab, src, 0, len(sentence))
    assert (d.code, d.span.line, d.span.col) == ("E100", 1, col)
    assert needle in d.message
    assert "expected" in d.help


def test_errors_are_located_in_the_enclosing_text(vocab, english):
    text = 'rule X\n  english "If x is stopped,\n    then x must stopp."\n'
    start = text.index("If")
    src = Source.of("f.rules", text)
    (d,) = raised(parse_english_rule, english, vocab, src, start, text.index('."') + 1)
    assert (d.span.path, d.span.line, d.span.col) == ("f.rules", 3, 21)


# ---- facts ------------------------------------------------------------------------------------
def test_fact_sentences(vocab, english):
    text = ("p1 is a pedestrian. P1 is in the path of v1.\n"
            "it is not the case that v1 can see p1. A vehicle v1 is stopped.\n"
            "v1 must yield to p1. An emergency vehicle e1 is using its siren.")
    nodes = parse_english_facts(english, vocab, Source.of("scene.txt", text))
    assert [type(n).__name__ for n in nodes] == ["AAtom", "AAtom", "ANot", "AAnd", "AModal",
                                                 "AAnd"]
    lits, diags = from_english(nodes, vocab)
    assert diags == []
    assert [str(x) for x in lits] == ["Pedestrian(p1)", "InPathOf(p1, v1)", "~CanSee(v1, p1)",
                                      "Vehicle(v1)", "Stopped(v1)", "MustYield(v1, p1)",
                                      "EmergencyVehicle(e1)", "EmergencyMode(e1)"]
    assert (lits[2].span.line, lits[2].span.col) == (2, 1)
    assert (lits[1].span.line, lits[1].span.col) == (1, 21)


def test_no_facts(vocab, english):
    assert parse_english_facts(english, vocab, Source.of("f", "  \n")) == ()


@pytest.mark.parametrize("text,col,needle", [
    ("p1 is a pedestrian", 19, "unexpected end of input"),
    ("p1 is a pedestrian and p1 is stopped.", 20, "unexpected 'and'"),
    ("p1 is a pedestrian. p1 is a giraffe.", 29, "unexpected 'giraffe'"),
])
def test_fact_errors(vocab, english, text, col, needle):
    (d,) = raised(parse_english_facts, english, vocab, Source.of("f", text))
    assert (d.code, d.span.col) == ("E100", col) and needle in d.message


def test_facts_checked_against_the_vocabulary(vocab, english):
    nodes = parse_english_facts(english, vocab, Source.of("f", "v1 is at p1. p1 is stopped."))
    lits, diags = from_english(nodes, vocab)
    assert [str(x) for x in lits] == ["At(v1, p1)", "Stopped(p1)"] and diags == []


# ---- the generated grammar --------------------------------------------------------------------
def test_generated_grammar_has_one_rule_per_template(vocab):
    text, rule_preds, noun_sorts = grammar_text(vocab)
    assert sorted(p for p, _ in rule_preds.values()) == sorted(
        p.name for p in vocab.predicates.values() if p.sort_of is None)
    assert {p: modal for p, modal in rule_preds.values()}["Yield"] is True
    assert {p: modal for p, modal in rule_preds.values()}["InPathOf"] is False
    assert sorted(noun_sorts.values()) == sorted(vocab.sorts)
    assert '"emergency" "vehicle"' in text
