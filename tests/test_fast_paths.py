"""The encoder's fast paths give the same numbers as the computations they replace.

- `rule_activation` (first order where it holds, on bit masks) against `score_rule`;
- `model.observations` (bit masks) against `language.distinct(observation_cubes(...))`;
- `ir.program.restrict` closures against the whole program's;
- `Closure.subjects_by_rule` against the derivations it summarises.
Exact equality throughout: the encoder's ties are broken on these numbers.
"""

from __future__ import annotations

import random

import numpy as np
import pytest

from golsc_rules.closure.engine import Engine
from golsc_rules.closure.generate import random_scene
from golsc_rules.comm.round import make_context
from golsc_rules.inductive.language import distinct, observation_cubes
from golsc_rules.inductive.model import (
    MEAN_FIELD_FREE,
    Evidence,
    Prior,
    WmcCache,
    observations,
    rule_activation,
    score_rule,
)
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.program import restrict


@pytest.fixture(scope="module")
def ctx():  # type: ignore[no-untyped-def]
    corpus, _ = load_corpus()
    return make_context(corpus)


def _evidence(m, rng: np.random.Generator, ents: tuple[str, ...], dense: bool):  # type: ignore[no-untyped-def]
    values = {}
    for p, pos in m.language.slots:
        for _ in range(int(rng.integers(0, 6 if dense else 2))):
            args = tuple(str(x) for x in rng.choice(ents, len(pos), replace=True))
            values[(p, args)] = bool(rng.random() < 0.5)
    return Evidence(ents, values)


def test_rule_activation_is_score_rules_activation_in_both_regimes(ctx) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(7)
    ents = tuple(f"e{i}" for i in range(7))
    first_order = grouped = 0
    calibrated = Prior("calibrated", rates={p: 0.3 for m in ctx.models for p in m.predicates})
    for i, m in enumerate(ctx.models):
        for dense in (False, True):
            ev = _evidence(m, rng, ents, dense)
            prior = calibrated if i % 3 == 0 else Prior()
            cache = WmcCache()
            want = score_rule(m, ev, prior, ents[:3], cache)
            got = rule_activation(m, ev, prior, ents[:3], WmcCache())
            assert np.array_equal(want.activation, got), m.rule_id
            first_order += want.approximate
            grouped += not want.approximate
    assert first_order > 20 and grouped > 20  # both paths were taken


def test_observations_on_masks_are_the_distinct_cubes(ctx) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(3)
    ents = tuple(f"e{i}" for i in range(5))
    for m in ctx.models[::4]:
        ev = _evidence(m, rng, ents, True)
        keys, cubes = observation_cubes(m.language, ents, ev.values)
        uniq, mult, which = distinct(cubes)
        k2, u2, mult2, which2 = observations(m.language, ents, ev.values)
        assert keys == k2 and uniq == u2
        assert np.array_equal(mult, mult2) and np.array_equal(which, which2)


def test_the_first_order_threshold_is_the_one_score_rule_uses(ctx) -> None:  # type: ignore[no-untyped-def]
    big = next(m for m in ctx.models if m.language.pair and m.language.T >= MEAN_FIELD_FREE + 2)
    ents = ("a", "b", "c")
    pred, pos = next(s for s in big.language.slots if len(s[1]) == 1)
    ev = Evidence(ents, {(pred, ("a",)): True})
    assert score_rule(big, ev, Prior(), ents).approximate
    assert np.array_equal(score_rule(big, ev, Prior(), ents).activation,
                          rule_activation(big, ev, Prior(), ents))


def test_restricted_programs_give_the_same_closures(ctx) -> None:  # type: ignore[no-untyped-def]
    program = ctx.engine.program
    rng = random.Random(11)
    for _ in range(25):
        scene = random_scene(ctx.vocab, program, rng, rng.randint(3, 7))
        names = {("~" if f.negated else "") + f.atom.pred for f in scene.facts}
        small = restrict(program, names)
        assert len(small.clauses) < len(program.clauses)
        whole = ctx.engine.closure(scene)
        part = Engine(small, ctx.vocab).closure(scene)
        assert whole.atoms() == part.atoms()
        assert whole.derivations() == part.derivations()


def test_subjects_by_rule_summarises_the_derivations(ctx) -> None:  # type: ignore[no-untyped-def]
    rng = random.Random(5)
    for _ in range(25):
        cl = ctx.engine.closure(random_scene(ctx.vocab, ctx.engine.program, rng, 5))
        want: dict[str, set[str]] = {}
        for d in cl.derivations():
            want.setdefault(d.rule_id, set()).add(d.atom.args[0])
        assert cl.subjects_by_rule() == want
