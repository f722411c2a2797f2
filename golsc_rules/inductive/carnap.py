"""Frequency layer of the probability engine: Carnap's lambda-continuum in log space.

Pure, vectorised functions for the Dirichlet--Categorical model of the paper's section
'The Frequency Layer' (eq:rsdc-dircat, eq:rsdc-mk, eq:rsdc-carnaprule, eq:rsdc-pred) and for
Carnap's lambda-gamma system, where type i has prior weight gamma_i instead of 1/K.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.special import gammaln

FloatArray = npt.NDArray[np.float64]

__all__ = [
    "FloatArray",
    "log_rising",
    "log_sequence_probability",
    "log_state_description",
    "log_state_description_gamma",
    "predictive",
    "predictive_gamma",
]

_GAMMA_SUM_TOL = 1e-9  # how far sum(gamma) may be from 1 (rounding of user-given weights)


def _result(x: FloatArray) -> Any:
    """A scalar for 0-d input and the array otherwise, as scipy.stats does."""
    return x[()] if x.ndim == 0 else x


def log_rising(a: npt.ArrayLike, m: npt.ArrayLike) -> FloatArray:
    r"""Natural log of the rising factorial :math:`(a)_m = \Gamma(a + m) / \Gamma(a)`.

    Parameters
    ----------
    a : array_like
        Base, finite and ``a > 0``.
    m : array_like
        Number of factors, ``m >= 0``; fractional ``m`` (soft counts) is allowed. Broadcast
        against `a`.

    Returns
    -------
    ndarray or float
        ``gammaln(a + m) - gammaln(a)``; exactly 0 where ``m == 0``.

    Notes
    -----
    The rising factorial of eq:rsdc-mk, :math:`(a)_m = a (a + 1) \cdots (a + m - 1)`.
    """
    a_arr = np.asarray(a, dtype=float)
    m_arr = np.asarray(m, dtype=float)
    if not np.all(np.isfinite(a_arr) & (a_arr > 0)):
        raise ValueError("log_rising: the base a must be finite and > 0")
    if np.any(~(m_arr >= 0)):
        raise ValueError("log_rising: the number of factors m must be >= 0")
    out = np.where(m_arr == 0, 0.0, gammaln(a_arr + m_arr) - gammaln(a_arr))
    return _result(np.asarray(out, dtype=float))


def _check_lam(lam: float) -> float:
    lam_f = float(lam)
    if not (np.isfinite(lam_f) and lam_f > 0):
        raise ValueError(f"lambda must be a finite number > 0, got {lam!r}")
    return lam_f


def _check_counts(counts: npt.ArrayLike) -> FloatArray:
    arr = np.asarray(counts, dtype=float)
    if arr.ndim != 1:
        raise ValueError(f"counts must be a 1-D array, got shape {arr.shape}")
    if arr.size == 0:
        raise ValueError("counts must have at least one type (K >= 1)")
    if not np.all(np.isfinite(arr) & (arr >= 0)):
        raise ValueError("counts must be finite and >= 0")
    return arr


def _check_gamma(gamma: npt.ArrayLike, k: int) -> FloatArray:
    arr = np.asarray(gamma, dtype=float)
    if arr.shape != (k,):
        raise ValueError(f"gamma must have one weight per type ({k}), got shape {arr.shape}")
    if not np.all(np.isfinite(arr) & (arr > 0)):
        raise ValueError("gamma weights must be finite and > 0")
    if abs(arr.sum() - 1.0) > _GAMMA_SUM_TOL:
        raise ValueError(f"gamma weights must sum to 1, got {arr.sum()!r}")
    return arr


def _log_sd(counts: FloatArray, alpha: FloatArray | float, lam: float) -> float:
    return float(np.sum(log_rising(alpha, counts)) - log_rising(lam, counts.sum()))


def log_state_description(counts: npt.ArrayLike, lam: float) -> float:
    r"""Log probability of a state description under the symmetric lambda-system.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Observation counts :math:`m_i \ge 0` of the K Q-sentence types (integers, or reals for
        soft counts).
    lam : float
        Carnap's :math:`\lambda > 0`, the total prior pseudo-count.

    Returns
    -------
    float
        :math:`\log c(\mathrm{SD})`, natural log.

    Notes
    -----
    eq:rsdc-mk:

    .. math:: c(\mathrm{SD}) = \frac{\prod_{i=1}^K (\lambda/K)_{m_i}}{(\lambda)_M},
              \qquad M = \sum_i m_i.
    """
    arr = _check_counts(counts)
    lam_f = _check_lam(lam)
    return _log_sd(arr, lam_f / arr.size, lam_f)


def log_state_description_gamma(counts: npt.ArrayLike, lam: float,
                                gamma: npt.ArrayLike) -> float:
    r"""Log probability of a state description under Carnap's lambda-gamma system.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Observation counts :math:`m_i \ge 0`.
    lam : float
        :math:`\lambda > 0`.
    gamma : array_like, shape (K,)
        Prior weights :math:`\gamma_i > 0` with :math:`\sum_i \gamma_i = 1`.

    Returns
    -------
    float
        :math:`\log \prod_i (\lambda\gamma_i)_{m_i} / (\lambda)_M`.

    Notes
    -----
    eq:rsdc-mk with the Dirichlet parameter :math:`\lambda\gamma_i` in place of
    :math:`\lambda/K`; ``gamma = 1/K`` recovers :func:`log_state_description`.
    """
    arr = _check_counts(counts)
    lam_f = _check_lam(lam)
    return _log_sd(arr, lam_f * _check_gamma(gamma, arr.size), lam_f)


def predictive(counts: npt.ArrayLike, lam: float) -> FloatArray:
    r"""Predictive distribution of the next observation's type.

    Parameters
    ----------
    counts : array_like, shape (K,)
        Observation counts so far.
    lam : float
        :math:`\lambda > 0`.

    Returns
    -------
    ndarray, shape (K,)
        :math:`\Pr(X_{M+1} = i \mid e) = (m_i + \lambda/K) / (M + \lambda)`.

    Notes
    -----
    eq:rsdc-pred; equals :math:`\frac{M}{M+\lambda}\frac{m_i}{M} +
    \frac{\lambda}{M+\lambda}\frac{1}{K}`.
    """
    arr = _check_counts(counts)
    lam_f = _check_lam(lam)
    return (arr + lam_f / arr.size) / (arr.sum() + lam_f)


def predictive_gamma(counts: npt.ArrayLike, lam: float, gamma: npt.ArrayLike) -> FloatArray:
    r"""Predictive distribution under the lambda-gamma system.

    Returns
    -------
    ndarray, shape (K,)
        :math:`(m_i + \lambda\gamma_i) / (M + \lambda)`.

    Notes
    -----
    eq:rsdc-pred with :math:`\lambda\gamma_i` in place of :math:`\lambda/K`.
    """
    arr = _check_counts(counts)
    lam_f = _check_lam(lam)
    return (arr + lam_f * _check_gamma(gamma, arr.size)) / (arr.sum() + lam_f)


def _previous_occurrences(seq: npt.NDArray[np.int64]) -> npt.NDArray[np.int64]:
    """For each position t, how often seq[t] occurred before t."""
    order = np.argsort(seq, kind="stable")
    ranks = np.arange(seq.size)
    run_start = np.r_[True, np.diff(seq[order]) != 0]
    starts = np.maximum.accumulate(np.where(run_start, ranks, 0))
    occ = np.empty_like(seq)
    occ[order] = ranks - starts
    return occ


def log_sequence_probability(sequence: npt.ArrayLike, K: int, lam: float) -> float:
    r"""Log probability of an ordered sequence by Carnap's sequential rule.

    Parameters
    ----------
    sequence : array_like of int
        Type indices :math:`X_1, \ldots, X_M` in ``range(K)``.
    K : int
        Number of types.
    lam : float
        :math:`\lambda > 0`.

    Returns
    -------
    float
        :math:`\sum_t \log \frac{m_{X_t}^{(t-1)} + \lambda/K}{(t-1) + \lambda}`.

    Notes
    -----
    The product of eq:rsdc-carnaprule over the sequence; it equals eq:rsdc-mk for the
    sequence's counts (the remark after eq:rsdc-mk).
    """
    seq = np.asarray(sequence, dtype=np.int64).ravel()
    lam_f = _check_lam(lam)
    if K < 1:
        raise ValueError(f"K must be >= 1, got {K}")
    if seq.size and (seq.min() < 0 or seq.max() >= K):
        raise ValueError(f"sequence entries must lie in range({K})")
    if seq.size == 0:
        return 0.0
    steps = np.arange(seq.size, dtype=float)
    previous = _previous_occurrences(seq).astype(float)
    return float(np.sum(np.log(previous + lam_f / K) - np.log(steps + lam_f)))
