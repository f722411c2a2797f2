"""The encoder's hypothesis options beside the paper's: per-duty hypotheses (`pair_activation`,
`Options.granularity`), the sceptical prior (`Prior.exception_rate`), and the grouped model's
memo by the multiset of cubes (`model.canonical`)."""

from __future__ import annotations

import numpy as np

from golsc_rules.comm import encoder as enc
from golsc_rules.comm.message import as_lit, code_for
from golsc_rules.comm.round import run_round, select_uplink, uplink_scorer
from golsc_rules.inductive.model import (
    SCEPTICAL_EXCEPTION_RATE,
    Evidence,
    Prior,
    WmcCache,
    pair_activation,
    rule_activation,
    sceptical_prior,
    score_rule,
)
from golsc_rules.ir.rounds import load_round
from golsc_rules.resources import corpus_dir
from test_fast_paths import _evidence, ctx  # noqa: F401 - the shared fixture and evidence


def test_pair_activation_is_score_rules_pairs_and_makes_the_subject_activation(ctx) -> None:  # type: ignore[no-untyped-def]
    rng = np.random.default_rng(17)
    ents = tuple(f"e{i}" for i in range(6))
    checked = 0
    for m in [m for m in ctx.models if m.language.pair][::3]:
        for dense in (False, True):
            ev = _evidence(m, rng, ents, dense)
            subjects = ents[:3]
            want = score_rule(m, ev, Prior(), subjects, WmcCache())
            got = pair_activation(m, ev, Prior(), subjects, WmcCache())
            assert got.shape == (3, len(ents))
            for i, s in enumerate(subjects):
                assert got[i, i] == 0.0  # no pair (s, s)
                for j, b in enumerate(ents):
                    if b != s:
                        assert got[i, j] == want.pairs[(s, b)], (m.rule_id, s, b)
            # the subject's hypothesis is "some pair of it": 1 - prod (1 - p)
            assert np.allclose(1.0 - np.prod(1.0 - got, axis=1), want.activation, atol=1e-12)
            checked += 1
    assert checked > 20


def test_the_grouped_memo_gives_the_numbers_of_a_fresh_model(ctx) -> None:  # type: ignore[no-untyped-def]
    """Evidence that moves the same literals to other entities is one multiset of cubes: the
    memo answers the second from the first, with the numbers a fresh cache computes."""
    m = next(m for m in ctx.models if m.language.pair and m.language.T <= 8)
    (p, pos), (q, qpos) = m.language.slots[0], m.language.slots[1]
    ents = ("a", "b", "c", "d")

    def ev(x: str, y: str) -> Evidence:
        args = (x, y)
        return Evidence(ents, {(p, tuple(args[i - 1] for i in pos)): True,
                               (q, tuple(args[i - 1] for i in qpos)): False})

    shared = WmcCache()
    first = rule_activation(m, ev("a", "b"), Prior(), ents, shared)
    moved = rule_activation(m, ev("c", "d"), Prior(), ents, shared)
    assert len(shared.grouped) == 1  # one model for both
    assert np.array_equal(moved, rule_activation(m, ev("c", "d"), Prior(), ents, WmcCache()))
    assert np.array_equal(moved, score_rule(m, ev("c", "d"), Prior(), ents).activation)
    assert not np.array_equal(first, moved)  # about other subjects


def test_the_sceptical_prior_lowers_only_the_exceptions_rates(ctx) -> None:  # type: ignore[no-untyped-def]
    m = ctx.model("RW-017")
    assert m.exception_slots
    premises = {s for t in m.terms for s, _ in t.body}
    rates = sceptical_prior().slot_rates(m)
    for i in range(m.language.T):
        want = SCEPTICAL_EXCEPTION_RATE if i in m.exception_slots else 0.5
        assert rates[i] == want
        assert i not in m.exception_slots or i not in premises
    # unknown exceptions weigh less: the activation of a rule with many rises
    ents = ("x", "y", "z")
    ev = Evidence(ents, {})
    sym = rule_activation(m, ev, Prior(), ents, WmcCache())
    sce = rule_activation(m, ev, sceptical_prior(), ents, WmcCache())
    assert np.all(sce > sym)
    assert Prior().key != sceptical_prior().key  # the caches keep them apart


def test_per_duty_hypotheses_are_pairs_and_a_proof_settles_only_its_pair(ctx) -> None:  # type: ignore[no-untyped-def]
    rnd, _ = load_round(corpus_dir() / "rounds" / "03-left-turn-truck.json", ctx.vocab)
    view = [as_lit(f) for f in rnd.view(rnd.vehicles[0])]
    duty = enc.Options(granularity="duty")
    scorer = uplink_scorer(ctx, view, duty, rnd.vehicles[0])
    pairwise = [r for r, on in scorer.pairwise.items() if on]
    assert pairwise, "some rule in play concludes a duty about two road users"
    for rid in pairwise:
        hyps = scorer.hypotheses[rid]
        assert all(len(h) == 2 for h in hyps)
        assert len(hyps) == len(scorer.subjects[rid]) * len(scorer.entities)
        assert scorer.targets[rid].shape == (len(hyps),)
    for rid, on in scorer.pairwise.items():
        if not on:
            assert all(len(h) == 1 for h in scorer.hypotheses[rid])
    # the view's own proofs: exactly the proved duty atoms have target 1
    proved = scorer.prove(view)
    for rid in pairwise:
        done = {h[:2] for h in proved.get(rid, set())}
        for h, t in zip(scorer.hypotheses[rid], scorer.targets[rid]):
            if h in done:
                assert t == 1.0
            elif h[0] == h[1]:
                assert t == 0.0


def test_per_duty_messages_are_deterministic_and_full_misses_nothing(ctx) -> None:  # type: ignore[no-untyped-def]
    rnd, _ = load_round(corpus_dir() / "rounds" / "02-pedestrian-truck.json", ctx.vocab)
    duty = enc.Options(granularity="duty", prior=sceptical_prior())
    v = rnd.vehicles[0]
    view = [as_lit(f) for f in rnd.view(v)]
    code = code_for(ctx.vocab, len(rnd.entities))
    a = select_uplink(ctx, view, "semantic", 8, "s", code, duty, v)
    b = select_uplink(ctx, view, "semantic", 8, "s", code, duty, v)
    assert a.atoms == b.atoms and len(a.atoms) == 8
    assert not any(r.missing for r in run_round(ctx, rnd, "full", None, 0, duty).vehicles)
