"""The FOL front end: operators, precedence, quantifiers, modal atoms, spans and syntax errors."""

from __future__ import annotations

import pytest

from conftest import fol_logic, raised
from golsc_rules.ir import formula as F
from golsc_rules.ir.formula import Modality
from golsc_rules.syntax import ast
from golsc_rules.syntax.fol import collect_comments, parse_literals, parse_rule_formula, \
    parse_rules_file
from golsc_rules.syntax.source import MAX_DEPTH, Source


def parse(text: str) -> ast.ARuleFormula:
    return parse_rule_formula(Source.of("t", text))


def shape(f: ast.AFormula) -> object:
    """A compact structural view of an AST formula: nested tuples and atom names."""
    if isinstance(f, ast.AAtom):
        return f"{f.name}({','.join(n.text for n in f.args)})"
    if isinstance(f, ast.AModal):
        return (f.modality, shape(f.atom))
    if isinstance(f, ast.ANot):
        return ("not", shape(f.arg))
    if isinstance(f, ast.AAnd):
        return ("and", *map(shape, f.args))
    if isinstance(f, ast.AOr):
        return ("or", *map(shape, f.args))
    if isinstance(f, ast.AImplies):
        return ("->", shape(f.left), shape(f.right))
    if isinstance(f, ast.AIff):
        return ("<->", shape(f.left), shape(f.right))
    return (f.kind, tuple(n.text for n in f.names), shape(f.body))


def body(text: str) -> object:
    """The shape of the body of `forall x, y. BODY -> must Stop(x)`."""
    rf = parse(f"forall x, y. ({text}) -> must Stop(x)")
    q = rf.formula
    assert isinstance(q, ast.AQuant) and isinstance(q.body, ast.AImplies)
    return shape(q.body.left)


# ---- operators --------------------------------------------------------------------------------
@pytest.mark.parametrize("text", [
    "A(x) & B(x)", "A(x) and B(x)", "A(x) ∧ B(x)", "A(x)&B(x)",
])
def test_conjunction_spellings(text):
    assert body(text) == ("and", "A(x)", "B(x)")


@pytest.mark.parametrize("text", ["A(x) | B(x)", "A(x) or B(x)", "A(x) ∨ B(x)"])
def test_disjunction_spellings(text):
    assert body(text) == ("or", "A(x)", "B(x)")


@pytest.mark.parametrize("text", ["~A(x)", "not A(x)", "¬A(x)", "~ A(x)"])
def test_negation_spellings(text):
    assert body(text) == ("not", "A(x)")


@pytest.mark.parametrize("text", ["A(x) -> B(x)", "A(x) → B(x)"])
def test_implication_spellings(text):
    assert body(text) == ("->", "A(x)", "B(x)")


@pytest.mark.parametrize("text", ["A(x) <-> B(x)", "A(x) ↔ B(x)"])
def test_iff_spellings(text):
    assert body(text) == ("<->", "A(x)", "B(x)")


@pytest.mark.parametrize("prefix", ["forall x, y.", "∀x, y.", "forall x, y:", "∀ x,y ."])
def test_forall_spellings(prefix):
    rf = parse(f"{prefix} A(x, y) -> must B(x)")
    assert shape(rf.formula) == ("forall", ("x", "y"), ("->", "A(x,y)", ("must", "B(x)")))


@pytest.mark.parametrize("quant", ["exists y.", "∃y.", "exists y:"])
def test_exists_spellings(quant):
    assert body(f"A(x) & ({quant} B(x, y))") == ("and", "A(x)", ("exists", ("y",), "B(x,y)"))


def test_unicode_and_ascii_give_the_same_ir(vocab):
    ascii_ = "forall x, y. Vehicle(x) & ~CanSee(x, y) | Stopped(y) -> must Yield(x, y)"
    uni = "∀x, y. Vehicle(x) ∧ ¬CanSee(x, y) ∨ Stopped(y) → must Yield(x, y)"
    words = "forall x, y. Vehicle(x) and not CanSee(x, y) or Stopped(y) -> must Yield(x, y)"
    logics = [fol_logic(t, vocab)[0] for t in (ascii_, uni, words)]
    assert logics[0] is not None and logics[0] == logics[1] == logics[2]


# ---- precedence -------------------------------------------------------------------------------
@pytest.mark.parametrize("text,expected", [
    ("A(x) | B(x) & C(x)", ("or", "A(x)", ("and", "B(x)", "C(x)"))),
    ("A(x) & B(x) | C(x)", ("or", ("and", "A(x)", "B(x)"), "C(x)")),
    ("~A(x) & B(x)", ("and", ("not", "A(x)"), "B(x)")),
    ("~(A(x) & B(x))", ("not", ("and", "A(x)", "B(x)"))),
    ("A(x) & B(x) -> C(x) | D(x)", ("->", ("and", "A(x)", "B(x)"), ("or", "C(x)", "D(x)"))),
    ("A(x) -> B(x) -> C(x)", ("->", "A(x)", ("->", "B(x)", "C(x)"))),
    ("(A(x) -> B(x)) -> C(x)", ("->", ("->", "A(x)", "B(x)"), "C(x)")),
    ("A(x) -> B(x) <-> C(x)", ("<->", ("->", "A(x)", "B(x)"), "C(x)")),
    ("A(x) <-> B(x) -> C(x)", ("<->", "A(x)", ("->", "B(x)", "C(x)"))),
    ("A(x) & B(x) & C(x)", ("and", "A(x)", "B(x)", "C(x)")),
    ("A(x) | B(x) | C(x)", ("or", "A(x)", "B(x)", "C(x)")),
    ("A(x) & (B(x) | C(x))", ("and", "A(x)", ("or", "B(x)", "C(x)"))),
    ("((A(x)))", "A(x)"),
])
def test_precedence(text, expected):
    assert body(text) == expected


def test_quantifier_scope_runs_to_the_closing_parenthesis():
    assert body("(exists y. A(x, y) & B(y)) & C(x)") == (
        "and", ("exists", ("y",), ("and", "A(x,y)", "B(y)")), "C(x)")


def test_quantifier_scope_runs_to_the_end_of_the_formula():
    rf = parse("forall x. A(x) -> must B(x) unless exists y. C(x, y) | D(y)")
    assert shape(rf.unless) == ("exists", ("y",), ("or", "C(x,y)", "D(y)"))


def test_iff_is_not_associative():
    d = raised(parse, "forall x. (A(x) <-> B(x) <-> C(x)) -> must D(x)")
    assert d[0].code == "E100"


# ---- unless -----------------------------------------------------------------------------------
def test_unless_applies_to_the_whole_rule():
    rf = parse("forall x, y. A(x) & B(x, y) -> must C(x, y) unless D(x) & E(y)")
    assert shape(rf.formula) == ("forall", ("x", "y"),
                                 ("->", ("and", "A(x)", "B(x,y)"), ("must", "C(x,y)")))
    assert shape(rf.unless) == ("and", "D(x)", "E(y)")


def test_no_unless_is_none():
    assert parse("forall x. A(x) -> must B(x)").unless is None


def test_unless_in_the_ir(vocab):
    logic, _, diags = fol_logic(
        "forall x. Stopped(x) -> must Stop(x) unless exists y. InPathOf(y, x) & Stopped(y)", vocab)
    assert diags == []
    assert logic.unless == F.Exists("y", F.And((F.Atom("InPathOf", ("y", "x")),
                                                 F.Atom("Stopped", ("y",)))))


# ---- modal atoms ------------------------------------------------------------------------------
@pytest.mark.parametrize("text,modality", [
    ("must Stop(x)", "must"), ("must not Stop(x)", "must_not"), ("may Stop(x)", "may"),
    ("should Stop(x)", "should"), ("must ~Stop(x)", "must_not"), ("must ¬Stop(x)", "must_not"),
])
def test_modal_atoms(text, modality):
    rf = parse(f"forall x. A(x) -> {text}")
    assert shape(rf.formula.body.right) == (modality, "Stop(x)")


@pytest.mark.parametrize("word", ["may", "should"])
def test_only_must_takes_not(word):
    d = raised(parse, f"forall x. A(x) -> {word} not Stop(x)")
    assert d[0].code == "E100"
    assert f"'{word} not' is not a modality" in d[0].message
    assert (d[0].span.line, d[0].span.col) == (1, 19)


@pytest.mark.parametrize("name,modality,pred", [
    ("MustYield", Modality.MUST, "Yield"), ("MustNotYield", Modality.MUST_NOT, "Yield"),
    ("MayYield", Modality.MAY, "Yield"), ("ShouldYield", Modality.SHOULD, "Yield"),
])
def test_modal_names_in_heads_and_bodies(vocab, name, modality, pred):
    logic, _, diags = fol_logic(f"forall x, y. {name}(y, x) & Stopped(x) -> {name}(x, y)", vocab)
    assert diags == []
    expected = F.Modal(modality, F.Atom(pred, ("x", "y")))
    assert logic.heads == (expected,)
    assert logic.body.args[0] == F.Modal(modality, F.Atom(pred, ("y", "x")))
    modal_words = {"must": "must", "must_not": "must not", "may": "may", "should": "should"}
    spelled, _, _ = fol_logic(
        f"forall x, y. {modal_words[modality.value]} {pred}(y, x) & Stopped(x) -> "
        f"{modal_words[modality.value]} {pred}(x, y)", vocab)
    assert spelled == logic


def test_modal_name_of_an_observable_is_unknown(vocab):
    _, _, diags = fol_logic("forall x. Stopped(x) -> MustStopped(x)", vocab)
    assert [(d.code, d.span.col) for d in diags] == [("V201", 25)]
    assert "did you mean 'Stopped'?" in diags[0].help


def test_modal_name_property():
    assert F.Modal(Modality.MUST_NOT, F.Atom("Overtake", ("x", "y"))).name == "MustNotOvertake"


# ---- literals ---------------------------------------------------------------------------------
def test_literal_list():
    lits = parse_literals(Source.of("f", "Pedestrian(p1), ~CanSee(v1, p1), must Yield(v1, p1),"
                                         " must not Stop(v1), MayProceed(v1)"))
    assert [(lit.atom.name, tuple(n.text for n in lit.atom.args), lit.negated, lit.modality)
            for lit in lits] == [
        ("Pedestrian", ("p1",), False, None), ("CanSee", ("v1", "p1"), True, None),
        ("Yield", ("v1", "p1"), False, "must"), ("Stop", ("v1",), False, "must_not"),
        ("MayProceed", ("v1",), False, None)]
    assert (lits[1].span.col, lits[1].span.end_col) == (17, 32)


def test_empty_literal_list():
    assert parse_literals(Source.of("f", "  ")) == ()


# ---- spans ------------------------------------------------------------------------------------
def test_spans_of_atoms_names_and_connectives():
    text = "forall x, y. Vehicle(x)\n  & InPathOf(y, x) -> must Yield(x, y)"
    rf = parse(text)
    q = rf.formula
    assert (q.span.line, q.span.col, q.span.end_line, q.span.end_col) == (1, 1, 2, 39)
    assert [(n.text, n.span.line, n.span.col) for n in q.names] == [("x", 1, 8), ("y", 1, 11)]
    imp = q.body
    conj = imp.left
    assert (conj.span.line, conj.span.col, conj.span.end_line, conj.span.end_col) == (1, 14, 2, 19)
    vehicle, inpath = conj.args
    assert (vehicle.span.line, vehicle.span.col, vehicle.span.end_col) == (1, 14, 24)
    assert (vehicle.name_span.col, vehicle.name_span.end_col) == (14, 21)
    assert (inpath.span.line, inpath.span.col, inpath.span.end_col) == (2, 5, 19)
    assert [(n.text, n.span.line, n.span.col) for n in inpath.args] == [("y", 2, 14), ("x", 2, 17)]
    head = imp.right
    assert (head.span.line, head.span.col, head.span.end_col) == (2, 23, 39)
    assert (head.atom.span.col, head.atom.name_span.col) == (28, 28)
    assert text[head.span.start:head.span.end] == "must Yield(x, y)"


def test_span_offsets_match_the_text():
    text = "∀x. ¬Stopped(x) → must Stop(x)"
    rf = parse(text)
    neg = rf.formula.body.left
    assert text[neg.span.start:neg.span.end] == "¬Stopped(x)"
    assert (neg.span.line, neg.span.col) == (1, 5)


def test_rule_file_spans_and_fields():
    text = ('# header comment\n'
            'rule TS-001 "A title"\n'
            '  handbook "Ch > topic"\n'
            '  statute "CVC 21800(a)"\n'
            '  statute "CVC 21801"\n'
            '  source "H24"\n'
            '  note "A note"  # trailing\n'
            '  fol forall x. Stopped(x)\n'
            '        -> must Stop(x)\n'
            '  english "If x is stopped, then x must stop."\n')
    tree = parse_rules_file(Source.of("f.rules", text))
    (r,) = tree.rules
    assert r.rule_id == "TS-001" and (r.id_span.line, r.id_span.col) == (2, 6)
    assert r.title.value == "A title" and (r.title.span.line, r.title.span.col) == (2, 13)
    assert [s.value for s in r.handbook] == ["Ch > topic"]
    assert (r.handbook[0].span.line, r.handbook[0].span.col) == (3, 12)
    assert [s.value for s in r.statutes] == ["CVC 21800(a)", "CVC 21801"]
    assert [s.value for s in r.sources] == ["H24"] and [s.value for s in r.notes] == ["A note"]
    assert r.fol_text == ("forall x. Stopped(x)\n        -> must Stop(x)",)
    assert r.fol[0].span.line == 8 and r.fol[0].span.col == 7
    assert r.english[0].value == "If x is stopped, then x must stop."
    assert r.english[0].content_start == text.index("If x")
    assert r.field_order == ("handbook", "statute", "statute", "source", "note", "fol", "english")
    assert [(c.text, c.span.line, c.span.col) for c in tree.comments] == [
        ("# header comment", 1, 1), ("# trailing", 7, 18)]


def test_comments_inside_strings_are_not_comments():
    src = Source.of("f", 'rule TS-001 "a # b"\n  note "#x" # real\n')
    assert [c.text for c in collect_comments(src)] == ["# real"]
    assert [c.text for c in parse_rules_file(src).comments] == ["# real"]


def test_strings_may_span_lines():
    tree = parse_rules_file(Source.of("f", 'rule TS-001 "t"\n  note "one\n  two"\n'))
    assert tree.rules[0].notes[0].value == "one\n  two"


def test_crlf_line_endings():
    text = 'rule TS-001 "t"\r\n  fol forall x. Stopped(x) -> must Stop(x)\r\n'
    (r,) = parse_rules_file(Source.of("f", text)).rules
    atom = r.fol[0].formula.body.left
    assert (atom.span.line, atom.span.col) == (2, 17)


def test_byte_order_mark_is_dropped(tmp_path):
    from golsc_rules.syntax.source import read_source
    p = tmp_path / "bom.rules"
    p.write_bytes(b'\xef\xbb\xbfrule TS-001 "t"\n')
    src = read_source(p)
    assert src.text.startswith("rule")
    assert parse_rules_file(src).rules[0].id_span.col == 6


def test_source_positions():
    src = Source.of("p", "ab\ncd\n\nef")
    assert [src.position(i) for i in (0, 1, 2, 3, 5, 6, 7, 8)] == [
        (1, 1), (1, 2), (1, 3), (2, 1), (2, 3), (3, 1), (4, 1), (4, 2)]
    assert src.line_text(2) == "cd" and src.line_text(3) == "" and src.line_text(4) == "ef"
    assert src.line_text(0) == "" and src.line_text(9) == ""
    assert str(src.span(3, 4)) == "p:2:1"


# ---- syntax errors ----------------------------------------------------------------------------
def first(text: str):
    return raised(parse_rules_file, Source.of("f.rules", text))[0]


def test_missing_parenthesis_is_located():
    d = first('rule TS-001 "t"\n  fol forall x. Stopped(x -> must Stop(x)\n')
    assert (d.code, d.span.line, d.span.col, d.span.end_col) == ("E100", 2, 27, 29)
    assert "unexpected '->'" in d.message and "')'" in d.help


def test_unexpected_end_of_input():
    d = first('rule TS-001 "t"\n  fol forall x. Stopped(x) ->\n')
    assert (d.code, d.span.line, d.span.col) == ("E100", 3, 1)
    assert "unexpected end of input" in d.message and "a predicate name" in d.help


def test_misspelt_keyword_gets_a_suggestion():
    d = first('rule TS-001 "t"\n  handbok "x"\n')
    assert (d.code, d.span.line, d.span.col) == ("E100", 2, 3)
    assert d.help.startswith("did you mean 'handbook'?")


def test_misspelt_unless_gets_a_suggestion():
    d = first('rule TS-001 "t"\n  fol forall x. Stopped(x) -> must Stop(x) unles Stopped(x)\n')
    assert (d.span.line, d.span.col) == (2, 44) and "did you mean 'unless'?" in d.help


def test_bad_rule_id():
    d = first('rule ts-001 "t"\n')
    assert (d.code, d.span.col) == ("E100", 6) and "a rule id like RW-008" in d.help


def test_unexpected_character():
    d = first('rule TS-001 "t"\n  fol forall x. Stopped(x) => must Stop(x)\n')
    assert (d.code, d.span.line, d.span.col) == ("E100", 2, 28)
    assert "unexpected character '='" in d.message


def test_unterminated_string():
    d = first('rule TS-001 "t"\n  note "abc\n')
    assert (d.code, d.span.line, d.span.col) == ("E106", 2, 8)


def test_exists_needs_parentheses_inside_a_conjunction():
    d = first('rule TS-001 "t"\n  fol forall x. Stopped(x) & exists y. InPathOf(y, x) '
              '-> must Stop(x)\n')
    assert (d.code, d.span.line, d.span.col) == ("E100", 2, 30)


def test_nesting_limit():
    # the atom's own parenthesis counts: MAX_DEPTH - 1 groups around an atom are the most
    ok = "(" * (MAX_DEPTH - 1) + "A(x)" + ")" * (MAX_DEPTH - 1)
    assert shape(parse(f"forall x. {ok} -> must B(x)").formula.body.left) == "A(x)"
    d = raised(parse, f"forall x. ({ok}) -> must B(x)")[0]
    assert (d.code, d.span.col) == ("E104", 10 + MAX_DEPTH + 2)
    deep = "forall x. " + "(" * (MAX_DEPTH + 1) + "A(x)" + ")" * (MAX_DEPTH + 1) + " -> must B(x)"
    d = raised(parse, deep)[0]
    assert (d.code, d.span.line, d.span.col) == ("E104", 1, 11 + MAX_DEPTH)


def test_parentheses_in_comments_and_strings_do_not_count():
    text = ('# ' + "(" * 200 + '\nrule TS-001 "' + "(" * 200 + '"\n'
            '  fol forall x. Stopped(x) -> must Stop(x)\n')
    assert len(parse_rules_file(Source.of("f", text)).rules) == 1
