"""Round trips: FOL text -> IR -> FOL -> IR, and IR -> English -> IR, on random and corpus rules."""

from __future__ import annotations

import pytest
from hypothesis import given, note

from conftest import english_logic, fol_logic
from golsc_rules.ir.build import build_rule_logic
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.render.english import rule_sentence
from golsc_rules.render.fol import rule_text
from golsc_rules.syntax.english import parse_english_rule
from golsc_rules.syntax.fol import parse_rule_formula
from golsc_rules.syntax.source import Source
from strategies import GenRule, rules


def _build(rule: GenRule, vocab):
    note(rule.text)
    logic, _, diags = fol_logic(rule.text, vocab)
    assert diags == [], [(d.code, d.message, str(d.span)) for d in diags]
    return logic


@given(rules())
def test_fol_text_builds_the_intended_ir(vocab, rule):
    """Operators, spellings, precedence and modal names all parse to the IR the text means."""
    logic = _build(rule, vocab)
    assert logic.body == rule.body
    assert logic.heads == rule.heads
    assert logic.unless == rule.unless
    assert set(logic.variables) == set(rule.universal)


@given(rules())
def test_fol_round_trip(vocab, rule):
    logic = _build(rule, vocab)
    text = rule_text(logic)
    note(text)
    again, _, diags = fol_logic(text, vocab)
    assert diags == []
    assert again == logic
    assert rule_text(again) == text


@given(rules(arrows=False))
def test_english_round_trip(vocab, english, rule):
    """Conditions of and, or, not and `there is some` (no -> or <->)."""
    assert not rule.arrows
    _english_round_trip(vocab, english, rule)


@given(rules())
def test_english_round_trip_with_arrows(vocab, english, rule):
    """English also reads '->' and '<->' in conditions: `(if A then B)`, `(A if and only if B)`."""
    _english_round_trip(vocab, english, rule)


def _english_round_trip(vocab, english, rule):
    logic = _build(rule, vocab)
    sentence = rule_sentence(vocab, logic)
    note(sentence)
    again, _, diags = english_logic(sentence, vocab, english)
    assert diags == [], [(d.code, d.message, str(d.span)) for d in diags]
    assert again == logic
    assert rule_sentence(vocab, again) == sentence


# ---- the bundled corpus -----------------------------------------------------------------------
def _corpus_rules():
    corpus, _ = load_corpus()
    return corpus, corpus.rules


_CORPUS, _RULES = _corpus_rules()


def test_the_bundled_corpus_has_rules():
    assert len(_RULES) > 0


@pytest.mark.parametrize("rule", _RULES, ids=[r.id for r in _RULES])
def test_corpus_rule_round_trips(rule):
    """FOL -> IR -> FOL, and FOL -> English -> FOL, give the same IR for every corpus rule."""
    vocab, english = _CORPUS.vocabulary, _CORPUS.english
    fol = rule_text(rule.logic)
    rf = parse_rule_formula(Source.of(rule.id, fol))
    logic, _, diags = build_rule_logic(rf, vocab)
    assert [d for d in diags if d.severity == "error"] == []
    assert logic == rule.logic, fol
    sentence = rule_sentence(vocab, rule.logic)
    src = Source.of(rule.id, sentence)
    logic, _, diags = build_rule_logic(parse_english_rule(english, vocab, src, 0, len(sentence)),
                                       vocab)
    assert [d for d in diags if d.severity == "error"] == []
    assert logic == rule.logic, f"{fol}\n{sentence}"
