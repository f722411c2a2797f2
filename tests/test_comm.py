"""The grouped rule model, the encoder and the round, on the real corpus and engine."""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from golsc_rules import inductive
from golsc_rules.comm import encoder as enc
from golsc_rules.comm.message import as_lit, code_for
from golsc_rules.comm.round import make_context, run_round
from golsc_rules.inductive.language import distinct, observation_cubes, partition
from golsc_rules.inductive.model import Evidence, Prior, score_rule
from golsc_rules.inductive.oracle import enumerated_activation
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.program import Kind, Lit
from golsc_rules.ir.rounds import load_round, parse_round
from golsc_rules.syntax.source import decode_source
from conftest import invoke

ROOT = Path(__file__).resolve().parent.parent
ROUNDS = sorted((ROOT / "corpus" / "rounds").glob("*.json"))

SMALL = {"entities": {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian", "w1": "crosswalk"},
         "views": {"v1": ["Approaching(v1, w1)", "CrosswalkAhead(v1)", "~Stopped(v1)",
                          "~Hydroplaning(v1)", "GoingStraight(v1)"],
                   "v2": ["InCrosswalk(p1)", "InPathOf(p1, v1)", "CanSee(v2, p1)",
                          "~Stopped(v2)", "~Hydroplaning(v2)", "GoingStraight(v2)"]}}


@pytest.fixture(scope="module")
def ctx():  # type: ignore[no-untyped-def]
    corpus, _ = load_corpus()
    return make_context(corpus)


def _small(ctx):  # type: ignore[no-untyped-def]
    rnd, diags = parse_round(decode_source(json.dumps(SMALL).encode(), "small.json"),
                             ctx.vocab)
    assert rnd is not None, diags
    return rnd


def test_reference_functions_are_importable() -> None:
    assert inductive.q_M(1.0, 0.25, 3) == pytest.approx(0.6015625)
    assert inductive.posterior_dial_unobserved(0.5, 1.0) == pytest.approx(0.5)
    assert inductive.generalization_prior_fixed(2, 0.5) == pytest.approx(0.25)
    assert inductive.generalization_prior_beta(1, 1.0, 1.0) == pytest.approx(0.5)
    assert np.isfinite(inductive.log_state_description([1, 0], 2.0))


def _model(ctx, rule_id):  # type: ignore[no-untyped-def]
    return next(m for m in ctx.models if m.rule_id == rule_id)


def _values(lits: list[Lit], ctx) -> dict:  # type: ignore[no-untyped-def]
    return enc.evidence_values(lits, ctx.vocab)


def test_complete_grounding_makes_activation_certain(ctx) -> None:  # type: ignore[no-untyped-def]
    m = _model(ctx, "RW-005")  # Vehicle(x) & Intersection(i) & Approaching(x, i) -> must Scan(x)
    lits = [Lit("Vehicle", ("v1",)), Lit("RoadUser", ("v1",)), Lit("Intersection", ("i1",)),
            Lit("Place", ("i1",)), Lit("Approaching", ("v1", "i1"))]
    ev = Evidence(("v1", "v2", "i1"), _values(lits, ctx))
    s = score_rule(m, ev, Prior(), ("v1", "v2"))
    assert s.activation[0] == pytest.approx(1.0)
    assert 0.0 < s.activation[1] < 1.0
    assert np.all((s.activation >= 0) & (s.activation <= 1))


def test_exception_lowers_activation_to_zero(ctx) -> None:  # type: ignore[no-untyped-def]
    m = _model(ctx, "RW-008")  # ... unless InsideIntersection(x) | RailVehicle(x) | ...
    base = [Lit("Vehicle", ("v1",)), Lit("Vehicle", ("v2",)),
            Lit("AtUncontrolledIntersection", ("v1",)), Lit("InsideIntersection", ("v2",)),
            Lit("CrossTraffic", ("v2", "v1")), Lit("PathsCross", ("v1", "v2"))]
    ents = ("v1", "v2")
    before = score_rule(m, Evidence(ents, _values(base, ctx)), Prior(), ("v1",))
    after = score_rule(m, Evidence(ents, _values(base + [Lit("InsideIntersection", ("v1",))],
                                                 ctx)), Prior(), ("v1",))
    assert before.activation[0] > 0.0
    assert after.activation[0] == 0.0


def test_soft_counts_sum_to_M(ctx) -> None:  # type: ignore[no-untyped-def]
    m = _model(ctx, "RW-008")
    lits = [Lit("Vehicle", ("v1",)), Lit("InsideIntersection", ("v2",)),
            Lit("CrossTraffic", ("v2", "v1")), Lit("CanSee", ("v1", "v2"), Kind.REPORTED_FALSE)]
    keys, cubes = observation_cubes(m.language, ("v1", "v2", "v3"), _values(lits, ctx))
    uniq, mult, _ = distinct(cubes)
    part = partition(m.language.T, uniq, mult)
    fixed = np.array([len(c) for c in uniq], dtype=float)
    leaf_fixed = m.language.T - part.log2_sizes
    soft = (part.member * np.exp2(fixed[None, :] - leaf_fixed[:, None])) @ mult
    assert soft.sum() == pytest.approx(len(keys)) and len(keys) == 6
    # every type lies in exactly one leaf: the leaves' sizes add up to K = 2^T
    assert np.exp2(part.log2_sizes - m.language.T).sum() == pytest.approx(1.0)


@pytest.mark.parametrize("rule_id", ["RW-005", "RW-007", "RW-003", "RW-012c", "TS-001",
                                     "RB-004"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_grouped_model_equals_enumeration(ctx, rule_id, seed) -> None:  # type: ignore[no-untyped-def]
    """Random literals over the rule's own predicates (so its cubes and exceptions are hit)."""
    m = _model(ctx, rule_id)
    assert m.language.T <= 12
    rng = np.random.default_rng(seed)
    ents = ("a", "b", "c")
    values = {}
    for pred, pos in m.language.slots:
        for args in itertools.permutations(ents, max(len(pos), 1)):
            if len(pos) == 2 and pos[0] == pos[1]:
                args = (args[0], args[0])
            if rng.random() < 0.35:
                values[(pred, args[:len(pos)])] = bool(rng.random() < 0.6)
    ev = Evidence(ents, values)
    grouped = score_rule(m, ev, Prior(), ents)
    for i, subject in enumerate(ents):
        assert grouped.activation[i] == pytest.approx(
            enumerated_activation(m, ev, Prior(), subject), rel=1e-9, abs=1e-12)


def test_atom_in_no_rule_has_zero_gain(ctx) -> None:  # type: ignore[no-untyped-def]
    rnd = _small(ctx)
    know = [as_lit(f) for f in rnd.view("v2")]
    scorer = enc.Scorer(ctx.models, ctx.vocab, know, {}, enc.Options())
    # every observable occurs in some corpus rule: take one in none of the rules in play
    unused = set(ctx.vocab.predicates) - set(scorer.by_pred)
    atom = next(Lit(p, ("v2", "p1")[:ctx.vocab.predicates[p].arity])
                for p in sorted(unused)
                if ctx.vocab.predicates[p].observable and p not in ctx.sort_preds
                and ctx.vocab.predicates[p].arity in (1, 2))
    loss = {r: scorer.rule_loss(r, c) for r, c in scorer.beliefs([]).items()}
    code = code_for(ctx.vocab, 4)
    assert enc._gain(scorer, enc.Unit((atom,)), [], set(), loss, code) == 0.0


@pytest.mark.parametrize("path", ROUNDS, ids=[p.stem for p in ROUNDS])
def test_full_never_misses_and_none_misses_cross_view_duties(ctx, path) -> None:  # type: ignore[no-untyped-def]
    rnd, diags = load_round(path, ctx.vocab)
    assert rnd is not None, diags
    full = run_round(ctx, rnd, "full", 25)
    assert all(not v.missing for v in full.vehicles)
    assert all(v.ul_sr in (None, 1.0) and v.dl_sr in (None, 1.0) for v in full.vehicles)
    none = run_round(ctx, rnd, "none", 25)
    missed = [m for v in none.vehicles for m in v.missing]
    assert missed, "every bundled round has a duty that needs another vehicle's view"
    assert all(not v.uplink and not v.downlink for v in none.vehicles)


def test_semantic_round_is_deterministic_and_sends_the_hidden_premise(ctx) -> None:  # type: ignore[no-untyped-def]
    rnd = _small(ctx)
    a = run_round(ctx, rnd, "semantic", 4)
    b = run_round(ctx, rnd, "semantic", 4)
    assert a == b
    v2 = next(v for v in a.vehicles if v.name == "v2")
    assert len(v2.uplink) <= 4
    assert "InPathOf(p1, v1)" in v2.uplink
    v1 = next(v for v in a.vehicles if v.name == "v1")
    assert not [m for m in v1.missing if m.startswith("MustYield")]


def test_uniform_is_seeded(ctx) -> None:  # type: ignore[no-untyped-def]
    rnd, _ = load_round(ROUNDS[0], ctx.vocab)
    one = run_round(ctx, rnd, "uniform", 10, seed=3)
    assert one == run_round(ctx, rnd, "uniform", 10, seed=3)
    assert one != run_round(ctx, rnd, "uniform", 10, seed=4)
    assert all(len(v.uplink) == 10 for v in one.vehicles)


def _process(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", "from golsc_rules.cli.main import run; run()",
                           *args],
                          capture_output=True, text=True, cwd=ROOT)


_cli = invoke


def test_round_command_json_fields_and_bytes(tmp_path: Path) -> None:
    path = tmp_path / "small.json"
    path.write_text(json.dumps(SMALL), encoding="utf-8")
    first = _cli("round", str(path), "--strategy", "uniform", "--budget", "3", "--format", "json")
    second = _cli("round", str(path), "--strategy", "uniform", "--budget", "3", "--format", "json")
    assert first.code == 0, first.stderr
    assert first.stdout == second.stdout
    data = json.loads(first.stdout)
    for v in data["vehicles"].values():
        assert {"holds", "missing", "uplink", "downlink", "ul_sr", "dl_sr", "bits"} <= set(v)
    semantic = [_cli("round", str(path), "--budget", "3", "--format", "json").stdout
                for _ in range(2)]
    assert semantic[0] == semantic[1] and json.loads(semantic[0])["strategy"] == "semantic"
    bad = tmp_path / "bad.json"
    bad.write_text('{"entities": {"v1": "vehicle"}, "views": {"v1": ["Stoped(v1)"]}}')
    out = _process("round", str(bad))  # a real process: the exit code and no traceback
    assert out.returncode == 2 and "bad.json:1:" in out.stderr and "Traceback" not in out.stderr


def test_score_and_calibrate_commands(tmp_path: Path) -> None:
    path = tmp_path / "small.json"
    path.write_text(json.dumps(SMALL), encoding="utf-8")
    out = _cli("score", str(path), "--for", "v2", "--budget", "3", "--format", "json")
    assert out.code == 0, out.stderr
    data = json.loads(out.stdout)
    assert len(data["message"]) == 3 and data["bits"] > 0
    assert all(0.0 <= h["posterior"] <= 1.0 for h in data["hypotheses"])
    priors = tmp_path / "priors.json"
    out = _cli("calibrate", str(path), "-o", str(priors))
    assert out.code == 0, out.stderr
    stored = json.loads(priors.read_text())
    assert stored["source"][0]["path"].endswith("small.json") and stored["rates"]
    assert all(0 < r < 1 for r in stored["rates"].values())
    out = _cli("score", str(path), "--prior", "calibrated", "--priors", str(priors),
               "--budget", "2", "--format", "json")
    assert out.code == 0, out.stderr


def _critical(rep) -> list[str]:  # type: ignore[no-untyped-def]
    return [m for v in rep.vehicles for m in v.missing if m.startswith(("MustStop", "MustYield"))]


def test_semantic_keeps_every_stop_and_yield_duty_on_round_02(ctx) -> None:  # type: ignore[no-untyped-def]
    """The short version of the slow sweep below (the truck sees the pedestrian in v1's path)."""
    rnd, _ = load_round(ROOT / "corpus" / "rounds" / "02-pedestrian-truck.json", ctx.vocab)
    rep = run_round(ctx, rnd, "semantic", 25)
    assert not _critical(rep)
    t1 = next(v for v in rep.vehicles if v.name == "t1")
    assert "InPathOf(p1, v1)" in t1.uplink and len(t1.uplink) == 25


@pytest.mark.slow
@pytest.mark.parametrize("path", ROUNDS, ids=[p.stem for p in ROUNDS])
def test_semantic_keeps_every_stop_and_yield_duty(ctx, path) -> None:  # type: ignore[no-untyped-def]
    rnd, _ = load_round(path, ctx.vocab)
    rep = run_round(ctx, rnd, "semantic", 25)
    assert not _critical(rep)
    srs = [v.ul_sr for v in rep.vehicles if v.ul_sr is not None]
    assert sum(srs) / len(srs) >= 0.85


@pytest.mark.parametrize("seed", [11, 12])
def test_generated_rounds(ctx, seed) -> None:  # type: ignore[no-untyped-def]
    """Held-out rounds from the seeded generator: full misses nothing, semantic is repeatable."""
    from golsc_rules.comm.generate import random_round

    data = random_round(ctx.vocab, seed, 2, 6, 30, ctx.engine.program)
    rnd, diags = parse_round(decode_source(json.dumps(data).encode(), "gen.json"), ctx.vocab)
    assert rnd is not None, diags
    assert all(not v.missing for v in run_round(ctx, rnd, "full", 10).vehicles)
    a = run_round(ctx, rnd, "semantic", 5, options=enc.Options(objective="distortion"))
    assert a == run_round(ctx, rnd, "semantic", 5, options=enc.Options(objective="distortion"))
    assert all(len(v.uplink) <= 5 and len(v.downlink) <= 5 for v in a.vehicles)


def test_singular_probability(ctx) -> None:  # type: ignore[no-untyped-def]
    from golsc_rules.inductive.model import singular_probability

    m = _model(ctx, "RW-005")
    slot = m.language.index[("Approaching", (1, 2))]
    lits = [Lit("Vehicle", ("v1",)), Lit("Approaching", ("v1", "i1")),
            Lit("Approaching", ("v2", "i1"), Kind.REPORTED_FALSE)]
    ev = Evidence(("v1", "v2", "i1"), _values(lits, ctx))
    assert singular_probability(m, ev, Prior(), ("v1", "i1"), ((slot, True),)) == 1.0
    assert singular_probability(m, ev, Prior(), ("v2", "i1"), ((slot, True),)) == 0.0
    unknown = singular_probability(m, ev, Prior(), ("i1", "v1"), ((slot, True),))
    assert 0.0 < unknown < 1.0
    both = singular_probability(m, ev, Prior(), ("i1", "v1"), ((slot, True), (slot, False)))
    assert both == 0.0  # a contradictory conjunction


def test_exact_marginal_equals_the_paper_sum_on_complete_observations(ctx) -> None:  # type: ignore[no-untyped-def]
    """A one-variable rule fully observed: soft counts are counts, and the grouped exact
    marginal equals exact.log_marginal_exact on the type counts; the mean-width value differs."""
    from golsc_rules.inductive.exact import log_marginal_exact

    m = next(m for m in ctx.models if not m.language.pair and 2 <= m.language.T <= 5)
    ents = ("a", "b", "c", "d")
    rng = np.random.default_rng(3)
    values = {(p, (e,)): bool(rng.random() < 0.5) for p, _ in m.language.slots for e in ents}
    s = score_rule(m, Evidence(ents, values), Prior(), ents, exact=True)
    T = m.language.T
    counts = np.zeros(2 ** T)
    for e in ents:
        counts[sum(1 << i for i, (p, _) in enumerate(m.language.slots) if values[(p, (e,))])] += 1
    assert s.log_c_exact == pytest.approx(log_marginal_exact(counts, 0.5, 2.0), rel=1e-9)
    assert s.log_c_mean_width != pytest.approx(s.log_c_exact, rel=1e-6)


def test_bench_rounds_runs(tmp_path: Path) -> None:
    """The selection table's script runs (its numbers are measured there, not asserted)."""
    out = tmp_path / "table.md"
    done = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_rounds.py"), "--only",
                           "full", "--only", "none", "--out", str(out)],
                          capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    rows = [line for line in out.read_text().splitlines() if line.startswith("| full")]
    assert rows and "| 100.0% | 100.0% | 0 | 0 |" in rows[0]


def test_mean_field_fallback_when_patterns_explode(ctx) -> None:  # type: ignore[no-untyped-def]
    """Past the leaf cap the model falls back to first order in 1/|B_t|; on evidence where the
    exact model runs, the two agree closely when the cubes are large."""
    m = _model(ctx, "RW-008")
    rng = np.random.default_rng(5)
    ents = tuple(f"e{i}" for i in range(5))
    values = {}
    for pred, pos in m.language.slots[:12]:
        for args in itertools.permutations(ents, len(pos)):
            if rng.random() < 0.3:
                values[(pred, args)] = bool(rng.random() < 0.5)
    ev = Evidence(ents, values)
    exact = score_rule(m, ev, Prior(), ents, mean_field_free=10**6)  # the grouped model
    approx = score_rule(m, ev, Prior(), ents, max_leaves=1)
    automatic = score_rule(m, ev, Prior(), ents)  # every cube leaves >= 12 slots free here
    assert automatic.approximate and np.allclose(automatic.activation, approx.activation)
    assert approx.approximate and not exact.approximate
    assert np.all((approx.activation >= 0) & (approx.activation <= 1))
    # RW-008's exceptions are its priorities' since issue 7 (the higher rules' bodies): the
    # first-order error measured on this evidence went from under 1e-3 to 1.4e-3
    assert np.allclose(approx.activation, exact.activation, atol=2e-3)


def test_bundled_priors_say_where_they_came_from() -> None:
    """corpus/vocab/priors.json was made from the bundled rounds as they are now (regenerate it
    with `golsc-rules calibrate corpus/rounds/*.json -o corpus/vocab/priors.json`)."""
    import hashlib

    from golsc_rules.comm.calibrate import load_priors

    path = ROOT / "corpus" / "vocab" / "priors.json"
    data = json.loads(path.read_text())
    assert sorted(s["path"] for s in data["source"]) == sorted(
        p.relative_to(ROOT).as_posix() for p in ROUNDS)
    for s in data["source"]:
        assert hashlib.sha256((ROOT / s["path"]).read_bytes()).hexdigest() == s["sha256"]
    prior = load_priors(path)
    assert prior.name == "calibrated" and all(0 < r < 1 for r in prior.rates.values())
