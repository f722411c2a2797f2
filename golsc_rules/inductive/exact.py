"""Exact marginal probability of evidence and exact posterior dials (Poisson-binomial sums).

eq:rsdc-expectation summed exactly over the number of unobserved types that exist, next to
the paper's mean-width approximation (eq:rsdc-optB, eq:rsdc-softmarg), plus the
full-enumeration oracle over all 2^K supports used by the tests. Cheap for local languages,
where K = 2^T is small and unobserved types fall into a few groups of equal dials.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.special import expit, logsumexp
from scipy.stats import binom

from golsc_rules.inductive.carnap import (
    FloatArray,
    _check_counts,
    _check_lam,
    log_rising,
    log_state_description,
)

__all__ = [
    "exact_mean_width",
    "exact_posterior_dial",
    "grouped_poisson_binomial",
    "log_L_w",
    "log_marginal_enumerate",
    "log_marginal_exact",
    "log_marginal_mean_width",
]

_ENUMERATE_MAX_K = 12  # 2^12 supports: the oracle's limit


def _result(x: FloatArray) -> Any:
    """A scalar for 0-d input and the array otherwise, as scipy.stats does."""
    return x[()] if x.ndim == 0 else x


def _check_rho(rho: npt.ArrayLike, k: int) -> FloatArray:
    arr = np.asarray(rho, dtype=float)
    if arr.ndim > 1 or (arr.ndim == 1 and arr.shape != (k,)):
        raise ValueError(f"rho must be a scalar or have one dial per type ({k})")
    if not np.all((arr >= 0) & (arr <= 1)):
        raise ValueError("rho must lie in [0, 1]")
    return np.broadcast_to(arr, (k,)).astype(float)


def _log(x: FloatArray) -> FloatArray:
    with np.errstate(divide="ignore"):
        return np.log(x)


def grouped_poisson_binomial(counts: npt.ArrayLike, probs: npt.ArrayLike) -> FloatArray:
    r"""Distribution of the number of successes among groups of equal-probability Bernoullis.

    Parameters
    ----------
    counts : array_like of int, shape (G,)
        Group sizes :math:`n_g \ge 0`.
    probs : array_like, shape (G,)
        Success probability :math:`p_g \in [0, 1]` shared by group g.

    Returns
    -------
    ndarray, shape (sum(counts) + 1,)
        :math:`\Pr(J = y)` for :math:`J = \sum_g \mathrm{Bin}(n_g, p_g)`.

    Notes
    -----
    :math:`\mathrm{PB}_{\mathcal U}` of eq:rsdc-poissonbinom, as a convolution of binomials.
    """
    n = np.asarray(counts)
    p = np.asarray(probs, dtype=float)
    if n.ndim != 1 or p.shape != n.shape:
        raise ValueError("counts and probs must be 1-D arrays of the same length")
    if not np.all((n >= 0) & (n == np.round(n))):
        raise ValueError("counts must be non-negative integers")
    if not np.all((p >= 0) & (p <= 1)):
        raise ValueError("probs must lie in [0, 1]")
    pmf = np.ones(1)
    for n_g, p_g in zip(n.astype(np.int64), p):
        pmf = np.convolve(pmf, binom.pmf(np.arange(n_g + 1), n_g, p_g))
    return pmf


def log_L_w(observed_counts: npt.ArrayLike, lam: float, w: npt.ArrayLike) -> FloatArray:
    r"""Log likelihood of the evidence given a support of width w containing the observed types.

    Parameters
    ----------
    observed_counts : array_like, shape (r,)
        Counts :math:`m_i` of the observed types (zeros contribute nothing).
    lam : float
        :math:`\lambda > 0`.
    w : array_like
        Support widths, ``w > 0`` (``w >= 0`` when nothing was observed).

    Returns
    -------
    ndarray or float
        :math:`\log L_w`, broadcast over `w`.

    Notes
    -----
    eq:rsdc-Lw:

    .. math:: L_w = \frac{\Gamma(\lambda)}{\Gamma(\lambda + M)}
                    \prod_{i \in \mathcal O} \frac{\Gamma(m_i + \lambda/w)}{\Gamma(\lambda/w)}.
    """
    m = np.asarray(observed_counts, dtype=float).ravel()
    lam_f = _check_lam(lam)
    w_arr = np.asarray(w, dtype=float)
    if not np.all(m >= 0):
        raise ValueError("observed_counts must be >= 0")
    m = m[m > 0]
    if m.size == 0:
        return _result(np.zeros(w_arr.shape))
    if not np.all(w_arr > 0):
        raise ValueError("support widths w must be > 0")
    per_type = log_rising(lam_f / w_arr[..., None], m)
    return _result(np.asarray(np.sum(per_type, axis=-1) - log_rising(lam_f, m.sum())))


def _prepare(counts: npt.ArrayLike, rho: npt.ArrayLike,
             lam: float) -> tuple[FloatArray, FloatArray, float, npt.NDArray[np.bool_]]:
    m = _check_counts(counts)
    return m, _check_rho(rho, m.size), _check_lam(lam), m > 0


def _unobserved_pb(rho_u: FloatArray) -> FloatArray:
    values, sizes = np.unique(rho_u, return_counts=True)
    return grouped_poisson_binomial(sizes, values)


def _log_terms(m: FloatArray, observed: npt.NDArray[np.bool_], lam: float,
               pb: FloatArray, extra: int = 0) -> FloatArray:
    """log PB(y) + log L_{r + extra + y} for y = 0 .. len(pb) - 1."""
    r = int(observed.sum())
    widths = r + extra + np.arange(pb.size, dtype=float)
    return np.asarray(_log(pb) + log_L_w(m[observed], lam, widths))


def log_marginal_exact(counts: npt.ArrayLike, rho: npt.ArrayLike, lam: float) -> float:
    r"""Exact log marginal probability of complete evidence.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Counts :math:`m_i \ge 0` of every type.
    rho : float or array_like, shape (K,)
        Prior existence dials.
    lam : float
        :math:`\lambda > 0`.

    Returns
    -------
    float
        :math:`\log c(e)`.

    Notes
    -----
    eq:rsdc-expectation:
    :math:`c(e) = \prod_{i \in \mathcal O} \rho_i \sum_y \mathrm{PB}_{\mathcal U}(y) L_{r+y}`,
    the unobserved types grouped by equal dial.
    """
    m, rho_arr, lam_f, observed = _prepare(counts, rho, lam)
    log_rho_o = float(np.sum(_log(rho_arr[observed])))
    pb = _unobserved_pb(rho_arr[~observed])
    return log_rho_o + float(logsumexp(_log_terms(m, observed, lam_f, pb)))


def log_marginal_mean_width(counts: npt.ArrayLike, rho: npt.ArrayLike, lam: float,
                            w_bar: npt.ArrayLike) -> FloatArray:
    r"""The paper's mean-width approximation of the log marginal probability of evidence.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Counts of every type; real soft counts (eq:rsdc-equalsplit) are allowed.
    rho : float or array_like, shape (K,)
        Prior existence dials.
    lam : float
        :math:`\lambda > 0`.
    w_bar : array_like
        Mean support width(s) :math:`\bar w > 0`.

    Returns
    -------
    ndarray or float
        :math:`\log c(e)` under the approximation, broadcast over `w_bar`.

    Notes
    -----
    eq:rsdc-optB, and with soft counts eq:rsdc-softmarg (:math:`\mathcal O` = the types with
    a positive count, :math:`M` = the sum of the counts):

    .. math:: c(e) \approx \prod_{i \in \mathcal O} \rho_i
              \frac{\Gamma(\lambda)}{\Gamma(\lambda + M)}
              \prod_{i \in \mathcal O} \frac{\Gamma(m_i + \bar\lambda)}{\Gamma(\bar\lambda)},
              \qquad \bar\lambda = \lambda / \bar w.
    """
    m, rho_arr, lam_f, observed = _prepare(counts, rho, lam)
    log_rho_o = float(np.sum(_log(rho_arr[observed])))
    return _result(np.asarray(log_rho_o + np.asarray(log_L_w(m[observed], lam_f, w_bar))))


def exact_posterior_dial(counts: npt.ArrayLike, rho: npt.ArrayLike, lam: float,
                         i: int) -> float:
    r"""Exact posterior existence dial :math:`\Pr(Z_i = 1 \mid e)` of type i.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Counts of every type (complete observations).
    rho : float or array_like, shape (K,)
        Prior existence dials.
    lam : float
        :math:`\lambda > 0`.
    i : int
        The type.

    Returns
    -------
    float
        1 for an observed type; otherwise
        :math:`\rho_i A_1 / ((1 - \rho_i) A_0 + \rho_i A_1)` with
        :math:`A_k = \sum_y \mathrm{PB}_{\mathcal U \setminus i}(y) L_{r + k + y}`.

    Notes
    -----
    The posterior dial of section 'Updating the Existence Dials' summed exactly; compare
    eq:rsdc-D3, which replaces the random width by :math:`\bar w`.
    """
    m, rho_arr, lam_f, observed = _prepare(counts, rho, lam)
    if not 0 <= i < m.size:
        raise ValueError(f"type index i must lie in range({m.size}), got {i}")
    if observed[i] or rho_arr[i] in (0.0, 1.0):
        return 1.0 if observed[i] else float(rho_arr[i])
    others = ~observed
    others[i] = False
    pb = _unobserved_pb(rho_arr[others])
    log_a0 = logsumexp(_log_terms(m, observed, lam_f, pb))
    log_a1 = logsumexp(_log_terms(m, observed, lam_f, pb, extra=1))
    odds = np.log(rho_arr[i]) - np.log1p(-rho_arr[i]) + log_a1 - log_a0
    return float(expit(odds))


def exact_mean_width(counts: npt.ArrayLike, rho: npt.ArrayLike, lam: float) -> float:
    r"""Exact posterior mean support width :math:`\mathbb{E}[|\mathcal S| \mid e]`.

    Returns
    -------
    float
        :math:`r + \sum_y y\, \Pr(J = y \mid e)`, with
        :math:`\Pr(J = y \mid e) \propto \mathrm{PB}_{\mathcal U}(y) L_{r+y}`.

    Notes
    -----
    The :math:`\bar w` that eq:rsdc-optB defines, summed exactly (eq:rsdc-expectation).
    """
    m, rho_arr, lam_f, observed = _prepare(counts, rho, lam)
    pb = _unobserved_pb(rho_arr[~observed])
    terms = _log_terms(m, observed, lam_f, pb)
    posterior = np.exp(terms - logsumexp(terms))
    return float(observed.sum() + posterior @ np.arange(pb.size))


def log_marginal_enumerate(counts: npt.ArrayLike, rho: npt.ArrayLike, lam: float) -> float:
    r"""Log marginal probability of evidence by enumerating all :math:`2^K` supports.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Counts of every type, ``K <= 12``.
    rho : float or array_like, shape (K,)
        Prior existence dials.
    lam : float
        :math:`\lambda > 0`.

    Returns
    -------
    float
        :math:`\log \sum_{\mathcal S} \Pr(\mathcal S)\, c(e \mid \mathcal S)`.

    Notes
    -----
    eq:rsdc-triple with eq:rsdc-hintikka: :math:`c(e \mid \mathcal S)` is eq:rsdc-mk in the
    language of the :math:`w = |\mathcal S|` types of the support. A test oracle only.
    """
    m, rho_arr, lam_f, observed = _prepare(counts, rho, lam)
    k = m.size
    if k > _ENUMERATE_MAX_K:
        raise ValueError(f"enumeration is an oracle for K <= {_ENUMERATE_MAX_K}, got K = {k}")
    supports = (np.arange(2 ** k)[:, None] >> np.arange(k)) & 1 == 1
    supports = supports[np.all(supports[:, observed], axis=1)]
    log_prior = np.where(supports, _log(rho_arr), _log(1 - rho_arr)).sum(axis=1)
    # The empty support is compatible only with empty evidence (M = 0), where c(e | S) = 1.
    inner = [log_state_description(m[s], lam_f) if s.any() else 0.0 for s in supports]
    return float(logsumexp(log_prior + np.asarray(inner)))
