"""Differential tests: the closure engine equals the set of ground derived atoms Z3 proves
entailed on the scene grounding (one grounding per scene: its model, then one check that no
other model flips a derived atom)."""

from __future__ import annotations

import random

import pytest
from graphs import random_graph, reach_rules

from golsc_rules.closure import compile_program
from golsc_rules.closure.generate import (
    random_scene,
    workload_rules,
    workload_scene,
    workload_vocabulary,
)
from golsc_rules.ir.cases import load_cases
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.program import Program
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.logic.entail import consequences
from golsc_rules.logic.verdict import SZS
from golsc_rules.resources import corpus_dir


@pytest.fixture(scope="module")
def bundled():
    corpus, _ = load_corpus()
    return corpus, compile_program(corpus)


def agree(vocab: Vocabulary, engine, scene: Scene) -> int:  # type: ignore[no-untyped-def]
    """Assert Z3 and the closure give the same derived atoms; return how many there are."""
    closure = [(a.pred, a.args) for a in engine.closure(scene).atoms()]
    z3_says = consequences(vocab, engine.program, scene)
    assert z3_says.verdict.status is SZS.THEOREM, z3_says.verdict.describe()
    assert list(z3_says.atoms) == closure
    return len(closure)


def run_random_scenes(bundled, seed: int, count: int) -> tuple[int, int, int]:
    corpus, engine = bundled
    rng = random.Random(seed)
    derived = blocked = negative = 0
    for i in range(count):
        scene = random_scene(corpus.vocabulary, engine.program, rng, rng.randint(2, 8))
        try:
            derived += agree(corpus.vocabulary, engine, scene)
        except AssertionError as exc:
            raise AssertionError(f"scene {i} of seed {seed}: {scene}") from exc
        negative += len(scene.negative())
        blocked += len(engine.closure(scene).atoms(hidden=True))
    return derived, blocked - derived, negative


def test_bundled_corpus_on_80_random_scenes(bundled):
    derived, blocked, negative = run_random_scenes(bundled, 20240601, 80)
    # the scenes exercise chains, exceptions that hold and reported-false facts
    assert derived > 160 and blocked > 160 and negative > 48


@pytest.mark.slow
def test_bundled_corpus_on_3000_random_scenes(bundled):
    derived, _, _ = run_random_scenes(bundled, 7, 3000)
    assert derived > 6000


def _case_scenes_agree(bundled, every: int) -> None:  # type: ignore[no-untyped-def]
    corpus, engine = bundled
    cases, _ = load_cases([corpus_dir() / "tests"], corpus.vocabulary, corpus.english,
                          {r.id for r in corpus.rules})
    assert len(cases) > 500
    chosen = cases[::every]
    assert sum(agree(corpus.vocabulary, engine, c.scene) for c in chosen) > len(chosen) // 2


def test_a_fifth_of_the_regression_case_scenes(bundled):
    """Every fifth case of the suite, in file order (all of them behind `slow`)."""
    _case_scenes_agree(bundled, 5)


@pytest.mark.slow
def test_bundled_regression_case_scenes(bundled):
    _case_scenes_agree(bundled, 1)


def test_generated_workload_agrees():
    vocab = workload_vocabulary()
    engine = compile_program(workload_rules(vocab, seed=3), vocab)
    rng = random.Random(5)
    total = 0
    for n in (2, 5, 8, 20):
        for dense in (False, True):
            total += agree(vocab, engine, workload_scene(vocab, rng, n, dense))
    assert total > 50


def test_recursive_program_agrees_on_random_graphs():
    engine = compile_program(reach_rules(free=True))
    program: Program = engine.program
    assert any(len(c) > 1 or c[0] == "MustReach" for c in program.components)
    vocab = Vocabulary({}, {}, frozenset(), ())
    rng = random.Random(11)
    total = 0
    for _ in range(60):
        scene = random_graph(rng, 9)
        total += agree(vocab, engine, scene)
    assert total > 200
