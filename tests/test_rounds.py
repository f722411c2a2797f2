"""Rounds (ir/rounds.py), fusion (comm/fusion.py), random rounds (comm/generate.py) and the
bundled rounds (corpus/rounds/), checked with the real closure engine over the corpus."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from conftest import REPO
from golsc_rules.closure.engine import Engine, compile_program
from golsc_rules.comm.fusion import Fusion, duties, full_scene, fuse
from golsc_rules.comm.generate import random_round
from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.formula import Atom
from golsc_rules.ir.rounds import Round, load_round, parse_round
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.lint.render import render_text
from golsc_rules.syntax.source import Source

ROUNDS = REPO / "corpus" / "rounds"
BUNDLED = sorted(ROUNDS.glob("*.json"))


@pytest.fixture(scope="module")
def corpus() -> Corpus:
    return load_corpus()[0]


@pytest.fixture(scope="module")
def vocab(corpus: Corpus) -> Vocabulary:
    return corpus.vocabulary


@pytest.fixture(scope="module")
def engine(corpus: Corpus) -> Engine:
    return compile_program(corpus)


def parse(text: str, vocab: Vocabulary, path: str = "round.json"
          ) -> tuple[Round | None, list[Diagnostic]]:
    return parse_round(Source.of(path, text), vocab)


def round_of(vocab: Vocabulary, entities: dict[str, str], views: dict[str, list[str]],
             rsu: list[str] | None = None) -> Round:
    data: dict = {"entities": entities, "views": views}
    if rsu is not None:
        data["rsu"] = rsu
    rnd, diags = parse(json.dumps(data), vocab)
    assert diags == [] and rnd is not None, diags
    return rnd


def texts(lits: tuple[GroundLiteral, ...] | list[GroundLiteral]) -> list[str]:
    return [str(x) for x in lits]


def must(engine: Engine, facts: tuple[GroundLiteral, ...]) -> set[str]:
    return {str(a) for a in duties(engine, facts)}


# ---- parsing --------------------------------------------------------------------------------
EXAMPLE = '''{"name": "example", "description": "two vehicles and the roadside unit",
 "entities": {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian", "t1": "large_vehicle",
              "i1": "intersection"},
 "views": {"v1": ["InPathOf(p1, v1)", "~CanSee(v1, p1)", "InPathOf(p1, v1)"],
           "v2": ["Approaching(v2, i1)"]},
 "rsu": ["Occludes(t1, v1)"]}
'''


def test_a_round_is_parsed(vocab: Vocabulary) -> None:
    rnd, diags = parse(EXAMPLE, vocab, "example.json")
    assert diags == [] and rnd is not None
    assert (rnd.name, rnd.description, rnd.path) == ("example", "two vehicles and the roadside "
                                                     "unit", "example.json")
    assert rnd.entities[:2] == (("v1", "vehicle"), ("v2", "vehicle"))
    assert rnd.sorts["t1"] == "large_vehicle"
    assert rnd.vehicles == ("v1", "v2")
    views = dict(rnd.views)
    assert texts(views["v1"]) == ["InPathOf(p1, v1)", "~CanSee(v1, p1)"]  # once, file order
    assert texts(views["v2"]) == ["Approaching(v2, i1)"]
    assert texts(rnd.rsu) == ["Occludes(t1, v1)"]
    assert rnd.disagreements == ()
    assert views["v1"][1].span is not None and views["v1"][1].span.line == 4


def test_a_view_is_the_vehicles_knowledge_with_sort_facts(vocab: Vocabulary) -> None:
    rnd, _ = parse(EXAMPLE, vocab)
    assert rnd is not None
    assert texts(rnd.view("v1")) == ["Vehicle(v1)", "RoadUser(v1)", "Object(v1)", "Pedestrian(p1)",
                                     "RoadUser(p1)", "Object(p1)", "InPathOf(p1, v1)", "~CanSee(v1, p1)"]
    assert texts(rnd.view("v2")) == ["Vehicle(v2)", "RoadUser(v2)", "Object(v2)", "Intersection(i1)",
                                     "Place(i1)", "Approaching(v2, i1)"]
    assert texts(rnd.rsu_view()) == ["Vehicle(v1)", "RoadUser(v1)", "Object(v1)", "LargeVehicle(t1)",
                                     "Vehicle(t1)", "RoadUser(t1)", "Object(t1)", "Occludes(t1, v1)"]
    assert [name for name, _ in rnd.sources()] == ["v1", "v2", "rsu"]
    assert dict(rnd.sources())["v2"] == rnd.view("v2")
    with pytest.raises(KeyError):
        rnd.view("p1")


def test_a_view_of_its_owner_alone_still_has_the_owners_sort(vocab: Vocabulary) -> None:
    rnd = round_of(vocab, {"v1": "motorcycle", "v2": "vehicle"}, {"v1": [], "v2": ["Stopped(v2)"]})
    assert texts(rnd.view("v1")) == ["Motorcycle(v1)", "Vehicle(v1)", "RoadUser(v1)", "Object(v1)"]
    assert [name for name, _ in rnd.sources()] == ["v1", "v2"]  # no rsu facts, no rsu source


# ---- bad round files ------------------------------------------------------------------------
ENT = '"entities": {"v1": "vehicle", "p1": "pedestrian"}'
BAD = [
    ("bad-json", '{"entities": {"v1": "vehicle",}, "views": {}}', "E130", 1, 31),
    ("not-an-object", '["v1"]', "E150", 1, 1),
    ("views-not-an-object", '{' + ENT + ',\n "views": ["Stopped(v1)"]}', "E150", 2, 2),
    ("view-not-a-list", '{' + ENT + ',\n "views": {"v1": "Stopped(v1)"}}', "E150", 2, 12),
    ("fact-not-a-string", '{' + ENT + ',\n "views": {"v1": ["Stopped(v1)", 7]}}', "E150", 2, 34),
    ("unknown-key", '{' + ENT + ',\n "views": {"v1": []},\n "facts": ["Stopped(v1)"]}', "E150",
     3, 2),
    ("rsu-not-a-list", '{' + ENT + ',\n "views": {"v1": []},\n "rsu": "Stopped(v1)"}', "E150",
     3, 2),
    ("view-of-undeclared", '{' + ENT + ',\n "views": {"v9": ["Stopped(v1)"]}}', "E151", 2, 12),
    ("view-of-pedestrian", '{' + ENT + ',\n "views": {"p1": ["Stopped(p1)"]}}', "E152", 2, 12),
    ("no-views", '{' + ENT + ',\n "views": {}}', "E153", 2, 2),
    ("duplicate-view", '{' + ENT + ',\n "views": {"v1": [], "v1": ["Stopped(v1)"]}}', "E154",
     2, 22),
    ("duplicate-entity", '{"entities": {"v1": "vehicle", "v1": "vehicle"},\n "views": {"v1": []}}',
     "E154", 1, 32),
    ("vehicle-named-rsu", '{"entities": {"rsu": "vehicle"},\n "views": {"rsu": []}}', "E155",
     2, 12),
    ("unknown-entity", '{' + ENT + ',\n "views": {"v1": ["InPathOf(p9, v1)"]}}', "E136", 2, 20),
    ("unknown-sort", '{"entities": {"v1": "vehicel"},\n "views": {"v1": []}}', "E133", 1, 15),
    ("non-observable", '{' + ENT + ',\n "views": {"v1": ["MustStop(v1)"]}}', "E135", 2, 20),
    ("unknown-predicate", '{' + ENT + ',\n "views": {"v1": ["Stoped(v1)"]}}', "V201", 2, 20),
    ("wrong-sort", '{' + ENT + ',\n "views": {"v1": ["Directs(v1, p1)"]}}', "V203", 2, 20),
    ("two-facts-in-one", '{' + ENT + ',\n "views": {"v1": ["Stopped(v1), Stopped(p1)"]}}',
     "E134", 2, 19),
    ("contradiction-in-a-view",
     '{' + ENT + ',\n "views": {"v1": ["CanSee(v1, p1)",\n  "~CanSee(v1, p1)"]}}', "E137", 3, 4),
    ("contradiction-in-the-rsu",
     '{' + ENT + ',\n "views": {"v1": []},\n "rsu": ["Stopped(p1)", "~Stopped(p1)"]}', "E137",
     3, 26),
    ("exclusive-in-a-view",
     '{' + ENT + ',\n "views": {"v1": ["FacesRed(v1)", "FacesGreen(v1)"]}}', "E138", 2, 36),
    ("exclusive-from-its-right-side",  # scene.py checks an exclusion from its left side only
     '{' + ENT + ',\n "views": {"v1": ["Oncoming(v1, p1)", "Circulating(v1)"]}}', "E138", 2, 20),
]


@pytest.mark.parametrize("text, code, line, col", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_round_files_give_located_diagnostics(vocab: Vocabulary, text: str, code: str,
                                                  line: int, col: int) -> None:
    rnd, diags = parse(text, vocab, "bad.json")
    assert rnd is None
    found = [(d.code, d.span.line, d.span.col) for d in diags if d.span is not None]
    assert (code, line, col) in found, found
    assert all(d.help for d in diags)
    shown = render_text(diags, lambda path: Source.of(path, text))
    assert f"bad.json:{line}:{col}: {code} error:" in shown and "help:" in shown


def test_a_within_view_contradiction_names_the_view(vocab: Vocabulary) -> None:
    _, diags = parse('{' + ENT + ',\n "views": {"v1": ["CanSee(v1, p1)", "~CanSee(v1, p1)"]}}',
                     vocab)
    assert [d.message for d in diags] == ["the view of v1 states both CanSee(v1, p1) and its "
                                          "negation"]


def test_every_error_of_a_view_is_reported_at_once(vocab: Vocabulary) -> None:
    text = ('{' + ENT + ',\n "views": {"p1": [], "v1": ["Stoped(v1)", "MustStop(v1)", '
            '"Stopped(v9)", 3]},\n "facts": []}')
    _, diags = parse(text, vocab)
    assert sorted(d.code for d in diags) == ["E135", "E136", "E150", "E150", "E152", "V201"]


def test_an_unreadable_or_binary_round_file(vocab: Vocabulary, tmp_path: Path) -> None:
    assert [d.code for d in load_round(tmp_path / "missing.json", vocab)[1]] == ["E110"]
    (tmp_path / "bad.json").write_bytes(b'{"entities": {"v1": "v\xe9hicle"}}')
    assert [d.code for d in load_round(tmp_path / "bad.json", vocab)[1]] == ["E101"]


def test_a_bad_round_is_shown_by_the_cli_helpers_without_a_traceback(
        vocab: Vocabulary, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from golsc_rules.cli.common import print_diagnostics

    path = tmp_path / "r.json"
    path.write_text('{' + ENT + ',\n "views": {"p1": ["Stopped(p1)"]}}', encoding="utf-8")
    _, diags = load_round(path, vocab, "r.json")
    print_diagnostics(diags, sources={"r.json": Source.of("r.json", path.read_text())})
    err = capsys.readouterr().err
    assert "r.json:2:12: E152 error: 'p1' is a pedestrian: only vehicles have views" in err
    assert '"p1": ["Stopped(p1)"]' in err and "help:" in err


# ---- disagreement ---------------------------------------------------------------------------
def test_disagreements_are_recorded_not_errors(vocab: Vocabulary) -> None:
    rnd = round_of(vocab, {"v1": "vehicle", "v2": "vehicle", "v3": "vehicle", "p1": "pedestrian"},
                   {"v1": ["CanSee(v1, p1)", "FacesGreen(v1)", "Circulating(v2)"],
                    "v2": ["~CanSee(v1, p1)", "Stopped(v2)"],
                    "v3": ["~CanSee(v1, p1)", "Stopped(v2)"]},
                   rsu=["FacesRed(v1)", "Oncoming(v2, v3)"])
    found = [(d.kind, texts(d.atoms), d.sources) for d in rnd.disagreements]
    assert found == [
        ("negation", ["CanSee(v1, p1)", "~CanSee(v1, p1)"], (("v1",), ("v2", "v3"))),
        ("exclusive", ["Circulating(v2)", "Oncoming(v2, v3)"], (("v1",), ("rsu",))),
        ("exclusive", ["FacesGreen(v1)", "FacesRed(v1)"], (("v1",), ("rsu",))),
    ]
    assert str(rnd.disagreements[0]) == "CanSee(v1, p1) (v1) vs ~CanSee(v1, p1) (v2, v3)"
    assert rnd.disagreements[0].atoms[0].span is not None  # located where first reported


def test_views_that_agree_have_no_disagreement(vocab: Vocabulary) -> None:
    rnd = round_of(vocab, {"v1": "vehicle", "v2": "vehicle"},
                   {"v1": ["Stopped(v2)", "ArrivedBefore(v1, v2)"],
                    "v2": ["Stopped(v2)", "ArrivedBefore(v1, v2)"]})
    assert rnd.disagreements == ()


# ---- fusion ---------------------------------------------------------------------------------
def fused(engine: Engine, vocab: Vocabulary, entities: dict[str, str],
          views: dict[str, list[str]], rsu: list[str] | None = None) -> Fusion:
    return fuse(engine, round_of(vocab, entities, views, rsu).sources())


VP = {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian"}


def test_fusion_without_disagreement_is_the_union_in_first_occurrence_order(
        engine: Engine, vocab: Vocabulary) -> None:
    rnd = round_of(vocab, VP, {"v1": ["InPathOf(p1, v1)", "Stopped(v2)"],
                               "v2": ["Stopped(v2)", "~CanSee(v1, p1)"]})
    result = fuse(engine, rnd.sources())
    assert result.disagreements == ()
    assert texts(result.facts) == ["Vehicle(v1)", "RoadUser(v1)", "Object(v1)", "Vehicle(v2)", "RoadUser(v2)", "Object(v2)",
                                   "Pedestrian(p1)", "RoadUser(p1)", "Object(p1)", "InPathOf(p1, v1)",
                                   "Stopped(v2)", "~CanSee(v1, p1)"]
    assert full_scene(engine, rnd) == result
    assert "MustStop(v1)" in must(engine, result.facts)  # PD-005c: premises from two views
    assert "MustStop(v1)" not in must(engine, rnd.view("v1"))


def test_fusion_keeps_the_report_whose_duties_are_a_superset(engine: Engine,
                                                             vocab: Vocabulary) -> None:
    result = fused(engine, vocab, VP, {"v1": ["~InPathOf(p1, v1)"], "v2": ["InPathOf(p1, v1)"]})
    (res,) = result.disagreements
    assert (str(res.kept), texts(res.dropped)) == ("InPathOf(p1, v1)", ["~InPathOf(p1, v1)"])
    assert res.reason.startswith("superset: ") and "MustSlow(v1)" in res.reason
    assert "~InPathOf(p1, v1)" not in texts(result.facts)


def test_fusion_keeps_a_negative_report_when_it_is_the_safer(engine: Engine,
                                                             vocab: Vocabulary) -> None:
    """~CanSee(v1, p1) adds MustStop(v1) (PD-005c): not seeing is the safer report here."""
    result = fused(engine, vocab, VP, {"v1": ["InPathOf(p1, v1)", "CanSee(v1, p1)"]},
                   rsu=["~CanSee(v1, p1)"])
    (res,) = result.disagreements
    assert str(res.kept) == "~CanSee(v1, p1)" and res.reason.startswith("superset: ")
    assert "MustStop(v1)" in must(engine, result.facts)


LEFT_TURN = {"v1": ["TurningLeft(v1)", "InsideIntersection(v1)", "Oncoming(v2, v1)"],
             "v2": ["Hazard(v2, v1)"]}


def test_fusion_keeps_the_report_with_more_duties(engine: Engine, vocab: Vocabulary) -> None:
    """With the hazard v1 yields (RW-017); without it v2 yields (RW-019) and, unable to see v1,
    slows (RW-029c): neither set contains the other, the second is larger."""
    views = {"v1": [*LEFT_TURN["v1"], "~CanSee(v2, v1)"], "v2": LEFT_TURN["v2"]}
    result = fused(engine, vocab, VP, views, rsu=["~Hazard(v2, v1)"])
    (res,) = result.disagreements
    assert str(res.kept) == "~Hazard(v2, v1)"
    assert res.reason.startswith("more-duties: ") and " 5 " in res.reason and " 4" in res.reason
    assert {"MustYield(v2, v1)", "MustSlow(v2)"} <= must(engine, result.facts)


def test_fusion_keeps_the_positive_report_on_a_tie(engine: Engine, vocab: Vocabulary) -> None:
    result = fused(engine, vocab, VP, LEFT_TURN, rsu=["~Hazard(v2, v1)"])
    (res,) = result.disagreements
    assert str(res.kept) == "Hazard(v2, v1)"
    assert res.reason.startswith("tie-positive: as many duties (4)")
    same = fused(engine, vocab, VP, {"v1": ["Stopped(p1)"], "v2": ["~Stopped(p1)"]})
    assert same.disagreements[0].reason.startswith("tie-positive: the same duties")
    assert str(same.disagreements[0].kept) == "Stopped(p1)"


def test_fusion_resolves_exclusive_reports(engine: Engine, vocab: Vocabulary) -> None:
    result = fused(engine, vocab, VP, {"v1": ["FacesGreen(v1)"]}, rsu=["FacesRed(v1)"])
    (res,) = result.disagreements
    assert res.disagreement.kind == "exclusive"
    assert (str(res.kept), texts(res.dropped)) == ("FacesRed(v1)", ["FacesGreen(v1)"])
    assert res.reason.startswith("superset: ") and "MustStop(v1)" in res.reason


def test_fusion_breaks_exclusive_ties_by_sources_then_text(engine: Engine,
                                                           vocab: Vocabulary) -> None:
    entities = {"v1": "vehicle", "v2": "vehicle", "v3": "vehicle"}
    two = fused(engine, vocab, entities, {"v1": ["ArrivedBefore(v2, v1)"],
                                          "v2": ["ArrivedBefore(v1, v2)"],
                                          "v3": ["ArrivedBefore(v2, v1)"]})
    assert str(two.disagreements[0].kept) == "ArrivedBefore(v2, v1)"
    assert two.disagreements[0].reason.startswith("tie-sources: the same duties")
    one = fused(engine, vocab, entities, {"v1": ["ArrivedBefore(v2, v1)"],
                                          "v2": ["ArrivedBefore(v1, v2)"]})
    assert str(one.disagreements[0].kept) == "ArrivedBefore(v1, v2)"
    assert one.disagreements[0].reason.startswith("tie-order: ")


def test_fusion_of_three_exclusive_reports_keeps_one(engine: Engine, vocab: Vocabulary) -> None:
    result = fused(engine, vocab, VP, {"v1": ["FacesGreen(v1)"], "v2": ["FacesYellow(v1)"]},
                   rsu=["FacesRed(v1)"])
    kept = [(str(r.kept), r.reason.split(":")[0]) for r in result.disagreements]
    assert kept == [("FacesRed(v1)", "superset"), ("FacesYellow(v1)", "earlier"),
                    ("FacesRed(v1)", "earlier")]
    signals = [str(f) for f in result.facts if f.atom.pred.startswith("Faces")]
    assert signals == ["FacesRed(v1)"]


def test_fusion_is_deterministic(engine: Engine, vocab: Vocabulary) -> None:
    rnd, _ = load_round(BUNDLED[4], vocab)
    assert rnd is not None
    assert fuse(engine, rnd.sources()) == fuse(engine, rnd.sources())


# ---- the bundled rounds ---------------------------------------------------------------------
def test_there_are_ten_bundled_rounds_listed_in_the_readme() -> None:
    assert [p.name[:3] for p in BUNDLED] == [f"{i:02d}-" for i in range(1, 11)]
    readme = (ROUNDS / "README.md").read_text(encoding="utf-8")
    for p in BUNDLED:
        assert p.name in readme, f"{p.name} is not listed in corpus/rounds/README.md"


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_a_bundled_round_needs_the_other_views(path: Path, engine: Engine,
                                               vocab: Vocabulary) -> None:
    """Valid; 2-4 vehicles whose views force a choice at k = 25; some Must* duty about a
    vehicle that only the fused views give."""
    rnd, diags = load_round(path, vocab)
    assert diags == [] and rnd is not None
    assert rnd.name and len(rnd.description) > 200
    assert 2 <= len(rnd.vehicles) <= 4
    for v in rnd.vehicles:
        assert 35 <= len(rnd.view(v)) <= 70, (v, len(rnd.view(v)))
    full = duties(engine, fuse(engine, rnd.sources()).facts)
    cross = {str(a) for v in rnd.vehicles
             for a in full - duties(engine, rnd.view(v)) if a.args[:1] == (v,)}
    assert cross, "no duty needs another view"
    for duty in re.findall(r"Must[A-Za-z]+\([a-z0-9, ]+\)", rnd.description):
        assert duty in {str(a) for a in full}, f"the description names {duty}, not derived"


# ---- random rounds --------------------------------------------------------------------------
def test_a_random_round_is_the_same_for_the_same_seed(vocab: Vocabulary) -> None:
    one = json.dumps(random_round(vocab, 7))
    assert one == json.dumps(random_round(vocab, 7))
    assert one != json.dumps(random_round(vocab, 8))


@pytest.mark.parametrize("seed", range(6))
def test_random_rounds_parse_back_without_diagnostics(seed: int, engine: Engine,
                                                      vocab: Vocabulary) -> None:
    data = random_round(vocab, seed, vehicles=3, entities=8, facts=60, program=engine.program,
                        disagreements=2)
    assert json.dumps(data) == json.dumps(random_round(vocab, seed, program=engine.program,
                                                       disagreements=2))
    rnd, diags = parse(json.dumps(data, indent=1), vocab, f"random-{seed}.json")
    assert diags == [] and rnd is not None
    assert len(rnd.vehicles) == 3
    assert all(vocab.is_subsort(rnd.sorts[v], "vehicle") for v in rnd.vehicles)
    reported = {f for _, lits in rnd.views for f in lits}
    assert len(reported) <= 62  # at most 60 facts, and the opposite reports of two
    assert [d.kind for d in rnd.disagreements] == ["negation"] * len(rnd.disagreements)
    assert len(rnd.disagreements) == 2
    fuse(engine, rnd.sources())


def test_a_random_round_adds_vehicles_the_scene_lacks(vocab: Vocabulary) -> None:
    data = random_round(vocab, 3, vehicles=4, entities=2, facts=10)
    rnd, diags = parse(json.dumps(data), vocab)
    assert diags == [] and rnd is not None and len(rnd.vehicles) == 4


def test_no_random_fact_relates_an_entity_to_itself(vocab: Vocabulary) -> None:
    """closure/generate.py can keep ArrivedSameTime(e5, e5) or Following(e1, e1) (which
    `exclusive Following(x, y), Following(y, x)` forbids); no sensor reports such a fact, and
    random rounds leave them out."""
    for seed in range(20):
        for facts in random_round(vocab, seed).get("views", {}).values():
            assert not any(re.fullmatch(r"~?\w+\((\w+), \1\)", f) for f in facts), facts


# ---- the docs -------------------------------------------------------------------------------
def test_the_python_example_of_docs_rounds_runs() -> None:
    text = (REPO / "docs" / "rounds.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)```", text, re.DOTALL)
    assert blocks, "docs/rounds.md has no python example"
    for block in blocks:
        exec(compile(block, "docs/rounds.md", "exec"), {})
