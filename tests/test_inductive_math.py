"""The probability engine's math core against hand values, the generative model and oracles.

Monte Carlo checks sample the paper's generative model (fixed seeds) and allow five standard
errors; the exact Poisson-binomial marginal is checked against full enumeration of the 2^K
supports, and the paper's mean-width approximation is measured against the exact sum.
"""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.special import betaln, digamma, gammaln

from golsc_rules.inductive.carnap import (
    log_rising,
    log_sequence_probability,
    log_state_description,
    log_state_description_gamma,
    predictive,
    predictive_gamma,
)
from golsc_rules.inductive.content import cont, gamma_s, semantic_entropy
from golsc_rules.inductive.exact import (
    exact_mean_width,
    exact_posterior_dial,
    grouped_poisson_binomial,
    log_L_w,
    log_marginal_enumerate,
    log_marginal_exact,
    log_marginal_mean_width,
)
from golsc_rules.inductive.support import (
    Dials,
    DialsNotConverged,
    generalization_prior_beta,
    generalization_prior_fixed,
    log_q_M,
    posterior_dial_partial,
    posterior_dial_partial_complement,
    posterior_dial_unobserved,
    q_M,
    solve_dials,
)

N_SE = 5.0  # Monte Carlo tolerance, in standard errors


def assert_mc(hits: np.ndarray, expected: float) -> None:
    """The sample mean of `hits` is within N_SE standard errors of `expected`."""
    mean = float(np.mean(hits))
    se = float(np.std(hits, ddof=1)) / math.sqrt(hits.size)
    assert abs(mean - expected) <= N_SE * se, (mean, expected, se)


def no_warnings():
    """Turn numpy's RuntimeWarnings (log(0), Gamma(0), 0/0) into failures."""
    ctx = warnings.catch_warnings()
    ctx.__enter__()
    warnings.simplefilter("error")
    return ctx


def sample_categorical(rng: np.random.Generator, theta: np.ndarray, m: int) -> np.ndarray:
    """m draws per row of theta (rows are probability vectors): shape (rows, m)."""
    cdf = np.cumsum(theta, axis=1)
    u = rng.random((theta.shape[0], m)) * cdf[:, -1:]
    return (u[:, :, None] >= cdf[:, None, :]).sum(axis=2)


def one_observed(k: int) -> tuple[np.ndarray, np.ndarray]:
    """Groups for a single completely observed type among k: sizes and log_miss."""
    return np.array([1.0, k - 1.0]), np.array([-np.inf, 0.0])


# --- carnap: the frequency layer ------------------------------------------------------------


def test_log_rising_is_the_rising_factorial():
    assert log_rising(0.7, 0) == 0.0
    assert log_rising(2.5, 3) == pytest.approx(math.log(2.5 * 3.5 * 4.5), rel=1e-13)
    assert log_rising(0.3, 1.5) == pytest.approx(math.lgamma(1.8) - math.lgamma(0.3), rel=1e-13)
    out = log_rising(np.array([0.5, 1.0]), np.array([[0], [2]]))
    assert out.shape == (2, 2) and np.all(out[0] == 0.0)
    with pytest.raises(ValueError):
        log_rising(0.0, 2)
    with pytest.raises(ValueError):
        log_rising(1.0, -1)


def test_log_state_description_hand_value():
    # K = 3, lam = 1.5, counts (2, 1, 0): (0.5)_2 (0.5)_1 / (1.5)_3 = 0.375 / 13.125 = 1/35.
    by_lgamma = (math.lgamma(1.5) - math.lgamma(4.5)
                 + (math.lgamma(2.5) - math.lgamma(0.5)) + (math.lgamma(1.5) - math.lgamma(0.5)))
    got = log_state_description([2, 1, 0], 1.5)
    assert got == pytest.approx(by_lgamma, rel=1e-13)
    assert got == pytest.approx(math.log(1 / 35), rel=1e-13)


def test_log_state_description_validates_inputs():
    for counts, lam in [([1, 2], 0.0), ([1, -1], 1.0), ([[1, 2]], 1.0), ([], 1.0),
                        ([1, np.nan], 1.0), ([1, 2], -np.inf)]:
        with pytest.raises(ValueError):
            log_state_description(counts, lam)


def test_state_description_by_sampling_frequencies():
    # eq:rsdc-mk: E[prod theta_i^m_i] for theta ~ Dir(lam/K).
    rng = np.random.default_rng(11)
    counts, lam = np.array([2, 1, 0, 1]), 2.0
    theta = rng.dirichlet(np.full(4, lam / 4), size=200_000)
    assert_mc(np.prod(theta ** counts, axis=1), math.exp(log_state_description(counts, lam)))


def test_state_description_by_sampling_sequences():
    # c(SD) is the probability of one ordered sequence of types under the generative model.
    rng = np.random.default_rng(12)
    target, k, lam = np.array([0, 2, 0]), 3, 1.5
    theta = rng.dirichlet(np.full(k, lam / k), size=200_000)
    hits = np.all(sample_categorical(rng, theta, target.size) == target, axis=1).astype(float)
    assert_mc(hits, math.exp(log_state_description(np.bincount(target, minlength=k), lam)))


@given(st.integers(1, 6).flatmap(lambda k: st.tuples(
    st.just(k), st.lists(st.integers(0, k - 1), max_size=25))),
    st.floats(0.05, 50.0))
def test_sequential_rule_multiplies_out_to_the_closed_form(k_seq, lam):
    k, seq = k_seq
    closed = log_state_description(np.bincount(np.array(seq, dtype=int), minlength=k), lam)
    seen = [0] * k
    by_loop = 0.0
    for t, x in enumerate(seq):
        by_loop += math.log((seen[x] + lam / k) / (t + lam))
        seen[x] += 1
    assert log_sequence_probability(seq, k, lam) == pytest.approx(closed, rel=1e-9, abs=1e-9)
    assert by_loop == pytest.approx(closed, rel=1e-9, abs=1e-9)


def test_predictive_is_the_convex_combination_and_the_ratio_of_state_descriptions():
    rng = np.random.default_rng(13)
    for _ in range(20):
        k = int(rng.integers(1, 9))
        counts = rng.integers(0, 6, size=k)
        counts[0] += 1
        lam = float(rng.uniform(0.1, 10))
        big_m = counts.sum()
        pred = predictive(counts, lam)
        mix = big_m / (big_m + lam) * counts / big_m + lam / (big_m + lam) / k
        np.testing.assert_allclose(pred, mix, rtol=1e-13)
        assert pred.sum() == pytest.approx(1.0, rel=1e-13)
        ratio = [math.exp(log_state_description(counts + np.eye(k, dtype=int)[i], lam)
                          - log_state_description(counts, lam)) for i in range(k)]
        np.testing.assert_allclose(pred, ratio, rtol=1e-10)


def test_lambda_gamma_system():
    counts, lam = np.array([3, 0, 1, 2]), 2.5
    uniform = np.full(4, 0.25)
    assert log_state_description_gamma(counts, lam, uniform) == pytest.approx(
        log_state_description(counts, lam), rel=1e-13)
    np.testing.assert_allclose(predictive_gamma(counts, lam, uniform), predictive(counts, lam))
    gamma = np.array([0.1, 0.2, 0.3, 0.4])
    pred = predictive_gamma(counts, lam, gamma)
    ratio = [math.exp(log_state_description_gamma(counts + np.eye(4, dtype=int)[i], lam, gamma)
                      - log_state_description_gamma(counts, lam, gamma)) for i in range(4)]
    np.testing.assert_allclose(pred, ratio, rtol=1e-10)
    rng = np.random.default_rng(14)
    theta = rng.dirichlet(lam * gamma, size=200_000)
    assert_mc(np.prod(theta ** counts, axis=1),
              math.exp(log_state_description_gamma(counts, lam, gamma)))
    for bad in ([0.5, 0.5, 0.5, -0.5], [0.25, 0.25, 0.25], [0.3, 0.3, 0.3, 0.3]):
        with pytest.raises(ValueError):
            log_state_description_gamma(counts, lam, bad)


# --- support: generalization priors, q_M, dials ---------------------------------------------


def test_generalization_prior_fixed_by_sampling():
    rng = np.random.default_rng(21)
    f, rho = 3, 0.3
    z = rng.random((200_000, f)) < rho
    assert_mc((~z.any(axis=1)).astype(float), generalization_prior_fixed(f, rho))
    assert generalization_prior_fixed(f, rho) == pytest.approx(0.7 ** 3, rel=1e-13)
    np.testing.assert_array_equal(generalization_prior_fixed([0, 2], 1.0), [1.0, 0.0])
    assert generalization_prior_fixed(2.0 ** 80, 1e-30) == pytest.approx(
        math.exp(-(2.0 ** 80) * 1e-30), rel=1e-12)


def test_generalization_prior_beta_by_sampling():
    # One rho ~ Beta(a, b) per draw, then f indicators sharing it.
    rng = np.random.default_rng(22)
    f, a, b = 4, 2.0, 3.0
    rho = rng.beta(a, b, size=200_000)
    z = rng.random((rho.size, f)) < rho[:, None]
    expected = math.exp(betaln(a, b + f) - betaln(a, b))
    assert_mc((~z.any(axis=1)).astype(float), expected)
    assert generalization_prior_beta(f, a, b) == pytest.approx(expected, rel=1e-13)
    assert generalization_prior_beta(0, a, b) == pytest.approx(1.0, rel=1e-14)
    # Beta(1, 1): B(1, 1 + f) / B(1, 1) = 1 / (f + 1).
    np.testing.assert_allclose(generalization_prior_beta(np.arange(5), 1, 1),
                               1 / (np.arange(5) + 1), rtol=1e-13)
    with pytest.raises(ValueError):
        generalization_prior_beta(1, 0.0, 1.0)


def test_q_M_hand_value():
    # Gamma(1) Gamma(3.75) / (Gamma(0.75) Gamma(4)) = 0.75 * 1.75 * 2.75 / 3! = 0.6015625.
    by_lgamma = math.exp(math.lgamma(1) + math.lgamma(3.75) - math.lgamma(0.75) - math.lgamma(4))
    assert q_M(1.0, 0.25, 3) == pytest.approx(by_lgamma, rel=1e-13)
    assert q_M(1.0, 0.25, 3) == pytest.approx(0.6015625, rel=1e-13)


def test_q_M_by_sampling_the_dirichlet_of_a_support():
    # A support of width w = 4 with lam = 1: an active type has lam_bar = 1/4; how often is
    # type 0 absent from M = 3 draws?
    rng = np.random.default_rng(23)
    theta = rng.dirichlet(np.full(4, 0.25), size=200_000)
    hits = ~np.any(sample_categorical(rng, theta, 3) == 0, axis=1)
    assert_mc(hits.astype(float), q_M(1.0, 0.25, 3))


def test_q_M_by_sampling_the_beta_marginal():
    rng = np.random.default_rng(24)
    lam, lam_bar, m = 1.7, 0.3, 5
    theta = rng.beta(lam_bar, lam - lam_bar, size=200_000)
    assert_mc((rng.binomial(m, theta) == 0).astype(float), q_M(lam, lam_bar, m))


def test_q_M_limits_and_validation():
    ctx = no_warnings()
    try:
        assert q_M(2.0, 0.5, 0) == 1.0
        assert q_M(2.0, 2.0, 0) == 1.0
        np.testing.assert_array_equal(q_M(2.0, 2.0, [1, 5]), [0.0, 0.0])
        assert log_q_M(2.0, 2.0, 3) == -np.inf
    finally:
        ctx.__exit__(None, None, None)
    assert np.all(np.diff(q_M(1.0, 0.2, np.arange(30))) < 0)
    for lam_bar in (0.0, -1.0, 2.5):
        with pytest.raises(ValueError):
            q_M(2.0, lam_bar, 3)


def test_log_q_M_keeps_precision_for_huge_widths():
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    lam, m = 1.0, 20
    for w in (1e3, 1e6, 2.0 ** 40, 2.0 ** 80):
        lam_bar = lam / w
        ref = (mpmath.loggamma(lam - mpmath.mpf(lam_bar) + m) - mpmath.loggamma(lam + m)
               - mpmath.loggamma(lam - mpmath.mpf(lam_bar)) + mpmath.loggamma(lam))
        assert log_q_M(lam, lam_bar, m) == pytest.approx(float(ref), rel=1e-9)
    # First order in lam_bar: -lam_bar (psi(lam + M) - psi(lam)).
    assert log_q_M(lam, 1e-24, m) == pytest.approx(
        -1e-24 * (digamma(lam + m) - digamma(lam)), rel=1e-12)
    # The series and the direct formula meet at the switch.
    edge = 1e-5 * lam
    assert log_q_M(lam, edge * (1 - 1e-12), m) == pytest.approx(
        log_q_M(lam, edge * (1 + 1e-12), m), rel=1e-9)


def test_posterior_dial_unobserved_is_bayes_rule():
    assert posterior_dial_unobserved(1.0, 0.0) == 1.0
    assert posterior_dial_unobserved(0.0, 0.7) == 0.0
    assert posterior_dial_unobserved(0.4, 0.5) == pytest.approx(0.2 / 0.8, rel=1e-14)
    # The generative model: Z ~ Bern(rho); if Z, theta ~ Beta(lam_bar, lam - lam_bar).
    rng = np.random.default_rng(25)
    rho, lam, lam_bar, m = 0.4, 1.0, 0.25, 3
    z = rng.random(400_000) < rho
    theta = np.where(z, rng.beta(lam_bar, lam - lam_bar, size=z.size), 0.0)
    unobserved = rng.binomial(m, theta) == 0
    assert_mc(z[unobserved].astype(float),
              posterior_dial_unobserved(rho, q_M(lam, lam_bar, m)))


def test_posterior_dial_partial_spans_the_three_groups():
    rho, q = 0.5, 0.6
    unobs = posterior_dial_unobserved(rho, q)
    miss = np.array([-np.inf, 2 * math.log1p(-1 / 4), 0.0])
    post = posterior_dial_partial(rho, q, miss)
    assert post[0] == 1.0 and post[2] == unobs
    assert unobs < post[1] < 1
    seen = 1 - (3 / 4) ** 2
    assert post[1] == pytest.approx(seen + (1 - seen) * unobs, rel=1e-14)
    np.testing.assert_allclose(posterior_dial_partial_complement(rho, q, miss), 1 - post,
                               rtol=1e-13)
    with pytest.raises(ValueError):
        posterior_dial_partial(rho, q, 0.1)


# --- solve_dials: the self-consistent mean width --------------------------------------------


def check_fixed_point(d: Dials, sizes: np.ndarray, lam: float, m: float) -> None:
    assert d.w_bar == pytest.approx(float(sizes @ d.rho_post), rel=1e-10)
    assert d.lam_bar == pytest.approx(lam / d.w_bar, rel=1e-14)
    assert d.q_M == pytest.approx(q_M(lam, d.lam_bar, m), rel=1e-10)


def test_solve_dials_converges_to_a_self_consistent_width():
    # K = 64: two uniquely observed types, 8 types in two cubes of size 4, 54 unobserved.
    sizes = np.array([1.0, 1.0, 4.0, 4.0, 54.0])
    miss = np.array([-np.inf, -np.inf, math.log1p(-1 / 4), 2 * math.log1p(-1 / 4), 0.0])
    lam, m, rho = 1.0, 20, 0.5
    d = solve_dials(sizes, miss, rho, lam, m)
    assert not d.degenerate and 1 < d.iterations < 200
    check_fixed_point(d, sizes, lam, m)
    assert d.rho_unobs == pytest.approx(posterior_dial_unobserved(rho, d.q_M), rel=1e-13)
    np.testing.assert_allclose(d.rho_post, posterior_dial_partial(rho, d.q_M, miss), rtol=1e-13)
    assert d.rho_post[0] == d.rho_post[1] == 1.0
    assert d.rho_unobs < d.rho_post[2] < d.rho_post[3] < 1
    assert d.rho_post[4] == d.rho_unobs < rho
    with pytest.raises(ValueError):
        d.rho_post[0] = 0.5
    with pytest.raises(AttributeError):
        d.w_bar = 3.0  # type: ignore[misc]


def test_solve_dials_from_cubes_soft_counts_and_grouping():
    # T = 3 slots (K = 8 types, bit j of a type = slot j); observation cubes fix some slots.
    types = np.arange(8)
    cubes = [{0: 1, 1: 0, 2: 1}, {0: 1}, {0: 1, 2: 0}, {1: 1}]  # slot -> value
    member = np.array([[all((t >> s) & 1 == v for s, v in c.items()) for t in types]
                       for c in cubes])
    sizes_b = member.sum(axis=1)
    soft = (member / sizes_b[:, None]).sum(axis=0)  # eq:rsdc-equalsplit
    assert soft.sum() == pytest.approx(len(cubes), rel=1e-14)
    with np.errstate(divide="ignore"):
        log_miss = np.where(member, np.log1p(-1 / sizes_b)[:, None], 0.0).sum(axis=0)
    assert log_miss[0b101] == -np.inf  # the complete observation
    per_type = solve_dials(np.ones(8), log_miss, 0.5, 2.0, len(cubes))
    patterns, inverse, counts = np.unique(log_miss, return_inverse=True, return_counts=True)
    grouped = solve_dials(counts.astype(float), patterns, 0.5, 2.0, len(cubes))
    assert grouped.w_bar == pytest.approx(per_type.w_bar, rel=1e-12)
    np.testing.assert_allclose(grouped.rho_post[inverse], per_type.rho_post, rtol=1e-12)
    # The soft marginal of eq:rsdc-softmarg at that width.
    observed = soft > 0
    by_hand = (observed.sum() * math.log(0.5) + gammaln(2.0) - gammaln(2.0 + len(cubes))
               + np.sum(gammaln(soft[observed] + 2.0 / grouped.w_bar)
                        - gammaln(2.0 / grouped.w_bar)))
    assert log_marginal_mean_width(soft, 0.5, 2.0, grouped.w_bar) == pytest.approx(
        by_hand, rel=1e-12)


def test_solve_dials_with_huge_groups_and_per_group_dials():
    sizes = np.array([1.0, 3.0, 2.0 ** 80])
    miss = np.array([-np.inf, math.log1p(-1 / 4), 0.0])
    ctx = no_warnings()
    try:
        d = solve_dials(sizes, miss, 0.5, 1.0, 20)
    finally:
        ctx.__exit__(None, None, None)
    assert d.w_bar == pytest.approx(2.0 ** 79, rel=1e-9) and np.isfinite(d.lam_bar)
    assert d.q_M == 1.0 and -1e-22 < log_q_M(1.0, d.lam_bar, 20) < 0  # q = 1 - O(1e-23)
    d2 = solve_dials([1.0, 30.0, 33.0], [-np.inf, 0.0, 0.0], [0.5, 0.2, 0.7], 1.0, 10)
    assert isinstance(d2.rho_unobs, np.ndarray) and d2.rho_unobs.shape == (3,)
    np.testing.assert_allclose(d2.rho_post[1:],
                               posterior_dial_unobserved([0.2, 0.7], d2.q_M), rtol=1e-13)
    check_fixed_point(d2, np.array([1.0, 30.0, 33.0]), 1.0, 10)


def test_solve_dials_without_observations_returns_the_prior():
    d = solve_dials([5.0, 11.0], [0.0, 0.0], [0.25, 0.5], 1.0, 0)
    assert d.q_M == 1.0 and d.iterations == 0 and not d.degenerate
    assert d.w_bar == pytest.approx(5 * 0.25 + 11 * 0.5)
    np.testing.assert_array_equal(d.rho_post, [0.25, 0.5])


@pytest.mark.parametrize("m", [3, 4, 5])
def test_degenerate_fixed_point_is_detected_in_a_small_language(m):
    # K = 3, lam = 1, one observed type: the width collapses onto 1 (spec section 6). The
    # slope of the map at w = 1 is lam Gamma(M) / (lam)_M * (K - 1) rho / (1 - rho) = 2 / M
    # here, so w = 1 attracts for M > 2; the exact posterior width stays well above 1.
    sizes, miss = one_observed(3)
    ctx = no_warnings()
    try:
        d = solve_dials(sizes, miss, 0.5, 1.0, m)
    finally:
        ctx.__exit__(None, None, None)
    assert d.degenerate
    assert d.w_bar == 1.0 and d.lam_bar == 1.0 and d.q_M == 0.0 and d.rho_unobs == 0.0
    np.testing.assert_array_equal(d.rho_post, [1.0, 0.0])
    assert exact_mean_width([m, 0, 0], 0.5, 1.0) > 1.3


def test_degenerate_fixed_point_in_k8_depends_on_lambda():
    sizes, miss = one_observed(8)
    for m in (2, 3, 4, 5):  # lam = 1: slope 7 / M > 1, w = 1 repels
        d = solve_dials(sizes, miss, 0.5, 1.0, m)
        assert not d.degenerate and d.w_bar > 3
    for m in (4, 5):  # lam = 8: slope 0.042 and 0.014, the width collapses
        assert solve_dials(sizes, miss, 0.5, 8.0, m).degenerate


def test_critical_slope_is_reported_as_not_converged():
    # K = 3, lam = 1, M = 2: the slope at w = 1 is exactly 1, the iterates crawl like 1/k.
    sizes, miss = one_observed(3)
    with pytest.raises(DialsNotConverged, match="last two widths"):
        solve_dials(sizes, miss, 0.5, 1.0, 2)


def test_dials_not_converged_after_max_iter():
    sizes = np.array([1.0, 1.0, 62.0])
    miss = np.array([-np.inf, -np.inf, 0.0])
    assert solve_dials(sizes, miss, 0.5, 1.0, 20).iterations > 1
    with pytest.raises(DialsNotConverged, match=r"last two widths 32\.0, 31\.") as err:
        solve_dials(sizes, miss, 0.5, 1.0, 20, max_iter=1)
    assert isinstance(err.value, ArithmeticError)


def test_solve_dials_validates_inputs():
    for args in [([1.0], [0.0, 0.0], 0.5, 1.0, 3), ([-1.0], [0.0], 0.5, 1.0, 3),
                 ([1.0], [0.5], 0.5, 1.0, 3), ([1.0], [0.0], 1.5, 1.0, 3),
                 ([1.0], [0.0], 0.5, 0.0, 3), ([1.0], [0.0], 0.5, 1.0, -1)]:
        with pytest.raises(ValueError):
            solve_dials(*args)


# --- exact: Poisson-binomial sums against enumeration ---------------------------------------


def direct_poisson_binomial(probs: np.ndarray) -> np.ndarray:
    pmf = np.array([1.0])
    for p in probs:
        pmf = np.r_[pmf * (1 - p), 0.0] + np.r_[0.0, pmf * p]
    return pmf


def test_grouped_poisson_binomial_equals_a_direct_dp():
    rng = np.random.default_rng(31)
    for _ in range(20):
        counts = rng.integers(0, 6, size=int(rng.integers(1, 5)))
        probs = rng.choice([0.0, 1.0, rng.random(), rng.random()], size=counts.size)
        got = grouped_poisson_binomial(counts, probs)
        assert got.shape == (counts.sum() + 1,)
        np.testing.assert_allclose(got, direct_poisson_binomial(np.repeat(probs, counts)),
                                   atol=1e-14)
        assert got.sum() == pytest.approx(1.0, rel=1e-12)


def test_log_L_w_is_the_state_description_of_a_width_w_language():
    m, lam = np.array([3.0, 1.0, 2.0]), 1.7
    widths = np.arange(3, 9)
    expected = [log_state_description(np.r_[m, np.zeros(w - 3)], lam) for w in widths]
    np.testing.assert_allclose(log_L_w(m, lam, widths), expected, rtol=1e-12)


def random_case(rng: np.random.Generator, k: int) -> tuple[np.ndarray, np.ndarray, float]:
    counts = rng.integers(0, 5, size=k) * (rng.random(k) < 0.5)
    counts[int(rng.integers(k))] += 1
    rho = rng.choice(rng.uniform(0.05, 0.95, size=3), size=k)  # a few equal-dial groups
    return counts, rho, float(rng.uniform(0.3, 8.0))


def test_exact_marginal_equals_enumeration():
    rng = np.random.default_rng(32)
    for k in range(2, 9):
        for _ in range(4):
            counts, rho, lam = random_case(rng, k)
            assert log_marginal_exact(counts, rho, lam) == pytest.approx(
                log_marginal_enumerate(counts, rho, lam), rel=1e-10)
            assert log_marginal_exact(counts, 0.5, lam) == pytest.approx(
                log_marginal_enumerate(counts, 0.5, lam), rel=1e-10)
    assert log_marginal_exact([0, 0, 0], 0.3, 1.0) == pytest.approx(0.0, abs=1e-14)
    assert log_marginal_exact([2, 0], [0.0, 0.5], 1.0) == -np.inf


def test_exact_marginal_by_sampling_the_generative_model():
    # Z_i ~ Bern(rho_i); theta ~ Dir(lam / w) on the support; c(e) = E[prod theta_i^m_i].
    rng = np.random.default_rng(33)
    counts, rho, lam, n = np.array([2, 1, 0, 0]), np.array([0.7, 0.6, 0.5, 0.3]), 1.5, 200_000
    z = rng.random((n, 4)) < rho
    value = np.zeros(n)
    for support in {tuple(row) for row in z}:
        rows = np.all(z == support, axis=1)
        s = np.array(support)
        if not s[counts > 0].all():
            continue
        theta = rng.dirichlet(np.full(s.sum(), lam / s.sum()), size=int(rows.sum()))
        value[rows] = np.prod(theta ** counts[s], axis=1)
    assert_mc(value, math.exp(log_marginal_exact(counts, rho, lam)))


def test_exact_posterior_dial_equals_enumeration():
    rng = np.random.default_rng(34)
    for k in range(2, 8):
        counts, rho, lam = random_case(rng, k)
        for i in range(k):
            if counts[i] > 0:
                assert exact_posterior_dial(counts, rho, lam, i) == 1.0
                continue
            forced = rho.copy()
            forced[i] = 1.0
            expected = math.exp(math.log(rho[i]) + log_marginal_enumerate(counts, forced, lam)
                                - log_marginal_enumerate(counts, rho, lam))
            assert exact_posterior_dial(counts, rho, lam, i) == pytest.approx(expected,
                                                                               rel=1e-10)


def enumerate_mean_width(counts: np.ndarray, rho: np.ndarray, lam: float) -> float:
    weights, widths = [], []
    for bits in itertools.product([False, True], repeat=counts.size):
        s = np.array(bits)
        if not s[counts > 0].all():
            continue
        prior = np.prod(np.where(s, rho, 1 - rho))
        weights.append(prior * math.exp(log_state_description(counts[s], lam)))
        widths.append(s.sum())
    return float(np.dot(weights, widths) / np.sum(weights))


def test_exact_mean_width_equals_enumeration():
    rng = np.random.default_rng(35)
    for k in range(2, 9):
        counts, rho, lam = random_case(rng, k)
        assert exact_mean_width(counts, rho, lam) == pytest.approx(
            enumerate_mean_width(counts, rho, lam), rel=1e-10)


def mean_width_errors(lam: float) -> tuple[list[float], list[float], list[float]]:
    """Relative error of eq:rsdc-optB against eq:rsdc-expectation, complete observations.

    Grid: K = 3..10, rho = 1/2, r = 1..K-1 observed types, M in {r, 2r + 1, 3K} split evenly.
    Returns the errors at the exact E[w | e], at the solved self-consistent width (not
    degenerate), and at degenerate solved widths.
    """
    at_exact, at_solved, at_degenerate = [], [], []
    for k in range(3, 11):
        for r in range(1, k):
            for m in sorted({r, 2 * r + 1, 3 * k}):
                counts = np.zeros(k)
                counts[:r] = m // r + (np.arange(r) < m % r)
                exact_log = log_marginal_exact(counts, 0.5, lam)
                w_exact = exact_mean_width(counts, 0.5, lam)
                at_exact.append(abs(math.expm1(
                    log_marginal_mean_width(counts, 0.5, lam, w_exact) - exact_log)))
                try:
                    d = solve_dials(np.r_[np.ones(r), k - r], np.r_[np.full(r, -np.inf), 0.0],
                                    0.5, lam, m)
                except DialsNotConverged:
                    continue  # K = 4, r = 1, M = 3: the critical slope (see above)
                err = abs(math.expm1(log_marginal_mean_width(counts, 0.5, lam, d.w_bar)
                                     - exact_log))
                (at_degenerate if d.degenerate else at_solved).append(err)
    return at_exact, at_solved, at_degenerate


def test_mean_width_approximation_error_is_measured_and_bounded():
    # Measured on this grid with lam = 1: at the exact E[w | e] the relative error of c(e)
    # reaches 0.664 (66%); at the solved self-consistent width 0.0002 to 0.855 (86%); at the
    # 9 degenerate widths (r = 1, M = 3K, and K = 3, M = 3) 1.22 to 54.5 (122% to 5445%).
    at_exact, at_solved, at_degenerate = mean_width_errors(1.0)
    assert max(at_exact) > 0.5 and max(at_exact) < 0.7
    assert min(at_solved) > 0 and max(at_solved) > 0.5 and max(at_solved) < 0.9
    assert len(at_degenerate) == 9 and min(at_degenerate) > 1.0 and max(at_degenerate) < 60


def test_mean_width_marginal_is_exact_when_every_type_is_observed():
    counts = np.array([2, 1, 3])
    assert log_marginal_mean_width(counts, 0.4, 1.3, 3.0) == pytest.approx(
        log_marginal_exact(counts, 0.4, 1.3), rel=1e-12)
    np.testing.assert_allclose(log_marginal_mean_width(counts, 0.4, 1.3, [3.0, 3.0]),
                               [log_marginal_exact(counts, 0.4, 1.3)] * 2, rtol=1e-12)


def test_enumeration_oracle_refuses_big_languages():
    with pytest.raises(ValueError):
        log_marginal_enumerate(np.ones(13), 0.5, 1.0)


# --- content -------------------------------------------------------------------------------


def test_content_of_the_papers_worked_example():
    states = list(itertools.product([True, False], repeat=2))  # (s, r), equiprobable

    def c(sentence):
        return sum(sentence(s, r) for s, r in states) / len(states)

    assert cont(c(lambda s, r: s and r)) == pytest.approx(3 / 4)
    assert cont(c(lambda s, r: s)) == pytest.approx(1 / 2)
    np.testing.assert_allclose(cont([0.0, 0.25, 1.0]), [1.0, 0.75, 0.0])


def test_semantic_entropy_and_its_reduction():
    assert semantic_entropy([0.5, 0.5]) == pytest.approx(0.5)
    assert semantic_entropy(0.5) == pytest.approx(0.25)
    assert semantic_entropy([0.5, 0.1], weights=[2.0, 1.0]) == pytest.approx(0.5 + 0.09)
    batch = semantic_entropy(np.array([[0.5, 0.1], [1.0, 0.0]]))
    np.testing.assert_allclose(batch, [0.34, 0.0])
    # Confirming moves probabilities towards 0 or 1: positive; partial evidence towards 1/2:
    # negative, and never clipped.
    assert gamma_s([0.5, 0.5], [0.9, 0.1]) == pytest.approx(0.5 - 0.18)
    assert gamma_s([0.9, 0.05], [0.5, 0.5]) == pytest.approx(0.09 + 0.0475 - 0.5)
    assert gamma_s([0.9, 0.05], [0.5, 0.5]) < 0
    np.testing.assert_allclose(gamma_s([0.5, 0.5], [[0.5, 0.5], [1.0, 0.0]]), [0.0, 0.5])


def test_content_validates_probabilities():
    for bad in (1.2, -0.1, np.nan, [0.5, 2.0]):
        with pytest.raises(ValueError):
            cont(bad)
        with pytest.raises(ValueError):
            semantic_entropy(bad)
        with pytest.raises(ValueError):
            gamma_s(0.5, bad)
    with pytest.raises(ValueError):
        semantic_entropy([0.5], weights=[-1.0])
