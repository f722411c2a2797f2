"""Differential tests: clingo (the PyPI package) on the ASP export gives our closure."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest
from conftest import run_cli
from graphs import random_graph, reach_rules

from golsc_rules.closure import compile_program
from golsc_rules.closure.generate import (
    random_scene,
    workload_rules,
    workload_scene,
    workload_vocabulary,
)
from golsc_rules.export import asp
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Program
from golsc_rules.ir.scene import Scene

clingo = pytest.importorskip("clingo")


def clingo_closure(program_text: str, facts_text: str, names: asp.AspNames
                   ) -> list[tuple[str, tuple[str, ...]]]:
    """The shown atoms of clingo's unique model, as (program predicate, entities)."""
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], program_text + facts_text)
    ctl.ground([("base", [])])
    models: list[list[tuple[str, tuple[str, ...]]]] = []
    with ctl.solve(yield_=True) as handle:
        for model in handle:
            models.append([(names.from_asp[s.name], tuple(_entity(a) for a in s.arguments))
                           for s in model.symbols(shown=True)])
    assert len(models) == 1, "a stratified program has exactly one answer set"
    return sorted(models[0])


def _entity(sym) -> str:  # type: ignore[no-untyped-def]
    return sym.string if sym.type == clingo.SymbolType.String else sym.name


def ours(engine, scene) -> list[tuple[str, tuple[str, ...]]]:  # type: ignore[no-untyped-def]
    return [(a.pred, a.args) for a in engine.closure(scene).atoms()]


@pytest.fixture(scope="module")
def corpus_engine():
    corpus, _ = load_corpus()
    engine = compile_program(corpus)
    names = asp.names(engine.program, list(corpus.vocabulary.predicates))
    return corpus, engine, names, asp.program_text(engine.program, names)


def _random_scenes_agree(corpus_engine, n: int) -> tuple[int, int, int]:  # type: ignore[no-untyped-def]
    corpus, engine, names, text = corpus_engine
    rng = random.Random(20240501)
    derived = blocked = negative = 0
    for i in range(n):
        scene = random_scene(corpus.vocabulary, engine.program, rng, rng.randint(2, 8))
        mine = ours(engine, scene)
        assert mine == clingo_closure(text, asp.facts_text(scene, names), names), f"scene {i}"
        derived += len(mine)
        negative += len(scene.negative())
        blocked += len(engine.closure(scene).atoms(hidden=True)) - len(mine)
    return derived, negative, blocked


def test_bundled_corpus_on_80_random_scenes(corpus_engine):
    derived, negative, blocked = _random_scenes_agree(corpus_engine, 80)
    # the generated scenes exercise what they should
    assert derived > 160 and negative > 48 and blocked > 160


@pytest.mark.slow
def test_bundled_corpus_on_1000_random_scenes(corpus_engine):
    derived, negative, blocked = _random_scenes_agree(corpus_engine, 1000)
    assert derived > 2000 and negative > 600 and blocked > 2000


def test_bundled_corpus_scene_with_strings_for_odd_entity_names(corpus_engine):
    corpus, engine, names, text = corpus_engine
    lits = [GroundLiteral(F.Atom("Vehicle", ("Not_a_constant",))),
            GroundLiteral(F.Atom("RoadUser", ("Not_a_constant",))),
            GroundLiteral(F.Atom("AtAllWayStop", ("Not_a_constant",)))]
    scene = Scene((("Not_a_constant", "vehicle"),), tuple(lits))
    mine = ours(engine, scene)
    assert ("MustStop", ("Not_a_constant",)) in mine
    assert mine == clingo_closure(text, asp.facts_text(scene, names), names)


def test_generated_workload_agrees_with_clingo():
    vocab = workload_vocabulary()
    engine = compile_program(workload_rules(vocab, seed=3), vocab)
    names = asp.names(engine.program, list(vocab.predicates))
    text = asp.program_text(engine.program, names)
    rng = random.Random(5)
    total = 0
    for n in (2, 5, 8, 20, 60):
        for dense in (False, True):
            scene = workload_scene(vocab, rng, n, dense)
            mine = ours(engine, scene)
            assert mine == clingo_closure(text, asp.facts_text(scene, names), names)
            total += len(mine)
    assert total > 100


def test_recursive_program_agrees_with_clingo():
    engine = compile_program(reach_rules())
    program: Program = engine.program
    names = asp.names(program)
    rng = random.Random(11)
    for _ in range(40):
        lits = random_graph(rng, 9).facts
        assert ours(engine, lits) == clingo_closure(asp.program_text(program, names),
                                                    asp.facts_text(lits, names), names)


def test_exported_file_read_by_clingo_gives_the_closure_command(tmp_path: Path):
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({
        "entities": {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian"},
        "facts": ["AtAllWayStop(v1)", "AtAllWayStop(v2)", "Stopped(v1)", "CrossTraffic(v2, v1)",
                  "ArrivedBefore(v2, v1)", "PathsCross(v1, v2)", "InPathOf(p1, v2)",
                  "~CanSee(v2, p1)"]}), encoding="utf-8")
    exported = run_cli("export", "--to", "asp", "--facts", scene)
    closure = run_cli("closure", "--facts", scene, "--format", "json")
    assert exported.code == 0 and closure.code == 0, exported.output + closure.output
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], exported.stdout)
    ctl.ground([("base", [])])
    shown: list[str] = []
    ctl.solve(on_model=lambda m: shown.extend(str(s) for s in m.symbols(shown=True)))
    expected = {d["atom"] for d in json.loads(closure.stdout)}
    assert "MustYield(v1, v2)" in expected and "MayProceed(v1)" not in expected
    assert sorted(shown) == sorted(asp_atom(a) for a in expected)


def asp_atom(text: str) -> str:
    name, _, rest = text.partition("(")
    return asp.snake(name) + "(" + rest.replace(" ", "")
