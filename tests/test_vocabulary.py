"""The vocabulary: sorts and their hierarchy, predicates, templates, exclusions, V21x errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from conftest import VOCAB_TEXT, codes_at
from golsc_rules.errors import GolscError
from golsc_rules.ir.formula import Modality
from golsc_rules.ir.vocabulary import Pattern, Template, build_vocabulary, camel, parse_template
from golsc_rules.syntax.english import build_english

P_A = 'observable P(a)\n  reads "{1} is p"\n  means "p"\n'


def build(tmp_path: Path, *texts: str):
    paths = []
    for i, text in enumerate(texts):
        p = tmp_path / f"{i}.vocab"
        p.write_text(text, encoding="utf-8")
        paths.append(p)
    return build_vocabulary(paths)


def diags_of(tmp_path: Path, text: str):
    return build(tmp_path, text)[1]


# ---- sorts ------------------------------------------------------------------------------------
def test_sorts_and_sort_predicates(vocab):
    assert set(vocab.sorts) == {"road_user", "vehicle", "emergency_vehicle", "pedestrian", "place",
                                "intersection"}
    ev = vocab.sorts["emergency_vehicle"]
    assert (ev.parent, ev.noun, ev.predicate) == ("vehicle", "emergency vehicle",
                                                   "EmergencyVehicle")
    p = vocab.predicates["EmergencyVehicle"]
    assert (p.kind, p.sorts, p.sort_of, p.arity) == ("observable", ("emergency_vehicle",),
                                                     "emergency_vehicle", 1)
    assert p.template.render(("x",)) == "x is an emergency vehicle"
    assert vocab.predicates["RoadUser"].template.render(("y",)) == "y is a road user"
    assert vocab.sort_predicate("intersection") == "Intersection"


@pytest.mark.parametrize("sort,camelled", [
    ("road_user", "RoadUser"), ("emergency_vehicle", "EmergencyVehicle"), ("lane", "Lane"),
    ("rail_crossing", "RailCrossing")])
def test_camel(sort, camelled):
    assert camel(sort) == camelled


def test_hierarchy(vocab):
    assert vocab.ancestors("emergency_vehicle") == ["emergency_vehicle", "vehicle", "road_user"]
    assert vocab.ancestors("place") == ["place"]
    assert vocab.is_subsort("emergency_vehicle", "road_user")
    assert vocab.is_subsort("vehicle", "vehicle")
    assert not vocab.is_subsort("road_user", "vehicle")
    assert not vocab.is_subsort("intersection", "road_user")


@pytest.mark.parametrize("a,b,ok", [
    ("vehicle", "pedestrian", False), ("emergency_vehicle", "pedestrian", False),
    ("pedestrian", "emergency_vehicle", False), ("road_user", "intersection", False),
    ("vehicle", "road_user", True), ("emergency_vehicle", "vehicle", True),
    ("road_user", "road_user", True), ("place", "intersection", True),
    ("pedestrian", "road_user", True),
])
def test_compatibility_follows_disjointness_up_the_hierarchy(vocab, a, b, ok):
    assert vocab.compatible(a, b) is ok
    assert vocab.compatible(b, a) is ok


def test_meet_is_the_narrower_sort(vocab):
    assert vocab.meet("road_user", "emergency_vehicle") == "emergency_vehicle"
    assert vocab.meet("emergency_vehicle", "road_user") == "emergency_vehicle"
    assert vocab.meet("vehicle", "vehicle") == "vehicle"


def test_sorts_may_be_declared_in_a_later_file(tmp_path):
    v, diags = build(tmp_path, 'sort b < a "b"\n' + P_A, 'sort a "a"\n')
    assert diags == []
    assert v.is_subsort("b", "a") and v.predicates["P"].sorts == ("a",)


def test_disjoint_lists_every_pair(tmp_path):
    v, diags = build(tmp_path, 'sort a "a"\nsort b "b"\nsort c "c"\ndisjoint a, b, c\n')
    assert diags == []
    assert v.disjoint == {frozenset(p) for p in (("a", "b"), ("a", "c"), ("b", "c"))}


# ---- predicates and templates -----------------------------------------------------------------
def test_predicates(vocab):
    p = vocab.predicates["InPathOf"]
    assert (p.kind, p.sorts, p.arity, p.observable, p.threshold) == (
        "observable", ("road_user", "road_user"), 2, True, None)
    assert p.template == Template((0, "is", "in", "the", "path", "of", 1))
    assert vocab.predicates["Stopped"].threshold == "speed < 0.1 m/s"
    y = vocab.predicates["Yield"]
    assert (y.kind, y.observable, y.meaning) == ("action", False,
                                                 "the first lets the second go first")
    assert p.span is not None and (p.span.line, p.span.col) == (12, 1)


def test_templates_render_with_a_modal_word(vocab):
    t = vocab.predicates["Yield"].template
    assert t.render(("x", "y"), "must not") == "x must not yield to y"
    assert t.render(("v1", "p1")) == "v1 yield to p1"
    paths = vocab.predicates["PathsCross"].template
    assert paths.parts[0] == "the" and paths.render(("a", "b")) == "the paths of a and b cross"


def test_parse_template_slots_out_of_order(vocab):
    span = vocab.predicates["InPathOf"].span
    t = parse_template("{2} is seen by {1}", 2, "observable", span)
    assert t.parts == (1, "is", "seen", "by", 0)
    assert t.render(("x", "y")) == "y is seen by x"


def test_template_words_may_hold_digits_dashes_and_apostrophes(tmp_path):
    v, diags = build(tmp_path, 'sort a "a"\nobservable P(a)\n  reads "{1} faces a don\'t-walk '
                               'signal 200"\n  means "p"\n')
    assert diags == []
    assert v.predicates["P"].template.render(("x",)) == "x faces a don't-walk signal 200"


def test_suggest_and_split_modal_name(vocab):
    assert vocab.suggest("InPath") == "InPathOf"
    assert vocab.suggest("stopped") == "Stopped"
    assert vocab.suggest("Zzzzzz") is None
    assert vocab.split_modal_name("MustNotOvertake") == (Modality.MUST_NOT, "Overtake")
    assert vocab.split_modal_name("ShouldStop") == (Modality.SHOULD, "Stop")
    assert vocab.split_modal_name("MustStopped") is None  # Stopped is observable
    assert vocab.split_modal_name("Yield") is None


def test_atom_checks_name_and_arity(vocab):
    assert vocab.atom("CanSee", ("x", "y")).args == ("x", "y")
    with pytest.raises(GolscError) as info:
        vocab.atom("CanSe", ("x", "y"))
    assert info.value.diagnostics[0].code == "V201"
    assert info.value.diagnostics[0].help == "did you mean 'CanSee'?"
    with pytest.raises(GolscError) as info:
        vocab.atom("CanSee", ("x",))
    d = info.value.diagnostics[0]
    assert (d.code, d.message, d.help) == ("V202", "'CanSee' takes 2 arguments, not 1",
                                           "write CanSee(x, y)")


# ---- exclusions -------------------------------------------------------------------------------
def test_exclusions(vocab):
    assert [(e.left, e.right) for e in vocab.exclusions] == [
        (Pattern(Modality.MUST, "Stop", ("x",)), Pattern(Modality.MUST, "Proceed", ("x",))),
        (Pattern(Modality.MUST, "Yield", ("x", "y")), Pattern(Modality.MUST, "Yield", ("y", "x"))),
    ]
    assert vocab.exclusions[0].span.line == VOCAB_TEXT.splitlines().index(
        "exclusive must Stop(x), must Proceed(x)") + 1


def test_exclusion_of_observables_and_must_not(tmp_path):
    v, diags = build(tmp_path, 'sort a "a"\n' + P_A + 'action Q(a)\n  reads "{1} q"\n  means "q"\n'
                     'exclusive P(x), must not Q(x)\n')
    assert diags == []
    (e,) = v.exclusions
    assert e.left == Pattern(None, "P", ("x",)) and e.right == Pattern(Modality.MUST_NOT, "Q",
                                                                        ("x",))


# ---- errors (V21x and friends), each with its location ----------------------------------------
@pytest.mark.parametrize("text,expected,needle", [
    ('sort a "a"\nsort a "b"\n', {("V210", 2, 1)}, "sort 'a' is declared twice"),
    ('sort a "a"\n' + P_A + P_A, {("V210", 5, 12)}, "predicate 'P' is declared twice"),
    ('sort a "a"\nobservable A(a)\n  reads "{1} is q"\n  means "q"\n', {("V210", 2, 12)},
     "predicate 'A' is declared twice"),
    ('sort a < b "a"\n', {("V211", 1, 10)}, "unknown sort 'b'"),
    ('sort a "a"\ndisjoint a, c\n', {("V211", 2, 13)}, "unknown sort 'c'"),
    ('sort a "a"\nobservable P(a, c)\n  reads "{1} is p {2}"\n  means "p"\n', {("V211", 2, 17)},
     "unknown sort 'c'"),
    ('sort a "a"\nobservable P(a)\n  reads "{1} is P"\n  means "p"\n', {("V212", 3, 9)},
     "template word 'P' is not a lower-case word"),
    ('sort a "a"\nobservable P(a)\n  reads "{1} is then p"\n  means "p"\n', {("V212", 3, 9)},
     "template word 'then' is reserved"),
    ('sort a "a"\nobservable P(a, a)\n  reads "{1} is p"\n  means "p"\n', {("V212", 3, 9)},
     "template must use each of {1}..{2} exactly once"),
    ('sort a "a"\nobservable P(a)\n  reads "{1} is p {1}"\n  means "p"\n', {("V212", 3, 9)},
     "exactly once"),
    ('sort a "a"\naction P(a, a)\n  reads "the {1} p {2}"\n  means "p"\n', {("V212", 3, 9)},
     "an action template must start with {1}"),
    ('sort a "a"\nobservable P(a)\n  reads "{1}"\n  means "p"\n', {("V212", 3, 9)},
     "template has no words"),
    ('sort a "a"\nobservable P(a)\n  reads "{1} is p"\n  reads "{1} is q"\n  means "p"\n',
     {("V213", 4, 9)}, "'reads' is given twice"),
    ('sort a "a"\nobservable P(a)\n  means "p"\n', {("V213", 2, 12)}, "'P' has no 'reads'"),
    ('sort a "a"\nobservable P(a)\n  reads "{1} is p"\n', {("V213", 2, 12)}, "'P' has no 'means'"),
    ('sort a "a"\naction P(a)\n  reads "{1} p"\n  means "p"\n  threshold "1 s"\n',
     {("V213", 5, 13)}, "only observable predicates have a threshold"),
    ('sort a < b "a"\nsort b < a "b"\n', {("V215", 1, 10), ("V215", 2, 10)},
     "is its own ancestor"),
    ('sort a "a"\nobservable P(a, a, a)\n  reads "{1} is p {2} {3}"\n  means "p"\n',
     {("V216", 2, 12)}, "'P' has 3 arguments"),
    ('sort a "a"\n' + P_A + 'action Q(a)\n  reads "{1} q"\n  means "q"\nexclusive must P(x), Q(x)\n',
     {("V217", 8, 11)}, "an action needs a modality and an observable takes none"),
    ('sort a "a"\n' + P_A + 'exclusive R(x), P(x)\n', {("V201", 5, 11)}, "unknown predicate 'R'"),
    ('sort a "a"\n' + P_A + 'exclusive P(x, y), P(x)\n', {("V202", 5, 11)}, "'P' takes 1"),
    ('sort a "a"\nobservable P(a)\n  reads "{1} is\n', {("E106", 3, 9)}, "unterminated string"),
    ('sort a "a"\nobservable P(a\n', {("E100", 3, 1)}, "unexpected end of input"),
    ('sort A "a"\n', {("E100", 1, 6)}, "syntax error in vocabulary file"),
])
def test_vocabulary_errors(tmp_path, text, expected, needle):
    diags = diags_of(tmp_path, text)
    assert codes_at(diags) == expected
    assert any(needle in d.message for d in diags), [d.message for d in diags]
    assert all(d.help for d in diags)


def test_a_cycle_is_broken_so_the_vocabulary_stays_usable(tmp_path):
    v, diags = build(tmp_path, 'sort a < b "a"\nsort b < a "b"\n' + P_A)
    assert {d.code for d in diags} == {"V215"}
    assert v.ancestors("a")[0] == "a" and len(v.ancestors("a")) <= 2


def test_unknown_parent_suggests_a_sort(tmp_path):
    (d,) = diags_of(tmp_path, 'sort vehicle "vehicle"\nsort car < vehicl "car"\n')
    assert d.code == "V211" and d.help == "did you mean 'vehicle'?"


def test_duplicate_declaration_across_files_names_the_first(tmp_path):
    _, diags = build(tmp_path, 'sort a "a"\n' + P_A, P_A)
    (d,) = diags
    assert d.code == "V210" and d.span.path.endswith("1.vocab") and "0.vocab:2:1" in d.help


def test_an_error_in_one_declaration_keeps_the_others(tmp_path):
    v, diags = build(tmp_path, 'sort a "a"\nobservable Bad(a)\n  reads "{1} is X"\n  means "x"\n'
                     + P_A)
    assert [d.code for d in diags] == ["V212"]
    assert "P" in v.predicates and "Bad" not in v.predicates


@pytest.mark.parametrize("extra,kind", [
    ('observable Q(a)\n  reads "{1} is p"\n  means "q"\n', "identical"),
    ('observable Q(a)\n  reads "{1} is p and q"\n  means "q"\n', "prefix"),
])
def test_ambiguous_templates_are_v218(tmp_path, extra, kind):
    v, diags = build(tmp_path, 'sort a "a"\n' + P_A + extra)
    assert diags == []
    with pytest.raises(GolscError) as info:
        build_english(v)
    (d,) = info.value.diagnostics
    assert d.code == "V218" and "ambiguous" in d.message and d.help


def test_the_test_vocabulary_builds_an_english_grammar(vocab):
    g = build_english(vocab)
    assert set(name for name, _ in g.rule_preds.values()) == {
        p.name for p in vocab.predicates.values() if p.sort_of is None}
    assert set(g.noun_sorts.values()) == set(vocab.sorts)
