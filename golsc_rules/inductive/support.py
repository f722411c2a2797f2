"""Support layer of the probability engine: existence dials, their posteriors, the mean width.

Pure, vectorised functions for the paper's sections 'Support Layer and Generalizations' and
'Updating the Existence Dials' (eq:rsdc-genprior, eq:rsdc-qN, eq:rsdc-D3, eq:rsdc-barm) plus
the specification's dial for partially instantiated types, and `solve_dials`, the
self-consistent mean support width of rem:rsdc-selfconsistency over groups of types.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.special import betaln, digamma, gammaln, polygamma

from golsc_rules.inductive.carnap import FloatArray

__all__ = [
    "DEGENERATE_GAP",
    "Dials",
    "DialsNotConverged",
    "generalization_prior_beta",
    "generalization_prior_fixed",
    "log_q_M",
    "posterior_dial_partial",
    "posterior_dial_partial_complement",
    "posterior_dial_unobserved",
    "q_M",
    "solve_dials",
]

# Below lam_bar / lam = 1e-5 log q_M is summed as a Taylor series in lam_bar: the direct
# difference of gammaln values cancels catastrophically when w_bar is huge (K = 2**80); the
# series' truncation error there is ~(1e-5)**3 relative.
_SERIES_RATIO = 1e-5

# A width within this of 1 (lam_bar within ~1e-6 of lam) whose floor (the width with every
# unobserved dial at 0) is <= 1 is the degenerate fixed point of the spec's section 6.
DEGENERATE_GAP = 1e-6


def _result(x: FloatArray) -> Any:
    """A scalar for 0-d input and the array otherwise, as scipy.stats does."""
    return x[()] if x.ndim == 0 else x


def _floats(*xs: npt.ArrayLike) -> list[FloatArray]:
    return [np.asarray(x, dtype=float) for x in xs]


def _check_unit(name: str, x: FloatArray) -> None:
    if not np.all((x >= 0) & (x <= 1)):
        raise ValueError(f"{name} must lie in [0, 1]")


def _check_positive(name: str, x: FloatArray) -> None:
    if not np.all(np.isfinite(x) & (x > 0)):
        raise ValueError(f"{name} must be finite and > 0")


def _check_nonnegative(name: str, x: FloatArray) -> None:
    if not np.all(x >= 0):
        raise ValueError(f"{name} must be >= 0")


# --- generalizations --------------------------------------------------------------------


def generalization_prior_fixed(f: npt.ArrayLike, rho: npt.ArrayLike) -> FloatArray:
    r"""Prior probability of a generalization with f forbidden types, fixed dial.

    Parameters
    ----------
    f : array_like
        Number of forbidden types, ``f >= 0``.
    rho : array_like
        Existence dial :math:`\rho \in [0, 1]` shared by the forbidden types.

    Returns
    -------
    ndarray or float
        :math:`(1 - \rho)^f`, computed as ``exp(f * log1p(-rho))``; 1 for ``f == 0``.

    Notes
    -----
    eq:rsdc-genprior, first case.
    """
    f_arr, rho_arr = _floats(f, rho)
    _check_nonnegative("f", f_arr)
    _check_unit("rho", rho_arr)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(f_arr == 0, 1.0, np.exp(f_arr * np.log1p(-rho_arr)))
    return _result(np.asarray(out, dtype=float))


def generalization_prior_beta(f: npt.ArrayLike, a: npt.ArrayLike,
                              b: npt.ArrayLike) -> FloatArray:
    r"""Prior probability of a generalization with f forbidden types, Beta-distributed dial.

    Parameters
    ----------
    f : array_like
        Number of forbidden types, ``f >= 0``.
    a, b : array_like
        Beta hyperparameters of the shared dial, ``a, b > 0`` (eq:rsdc-dials).

    Returns
    -------
    ndarray or float
        :math:`B(a, b + f) / B(a, b)`, computed with ``betaln``.

    Notes
    -----
    eq:rsdc-genprior, second case: :math:`\mathbb{E}[(1 - \rho)^f]` for
    :math:`\rho \sim \mathrm{Beta}(a, b)`.
    """
    f_arr, a_arr, b_arr = _floats(f, a, b)
    _check_nonnegative("f", f_arr)
    _check_positive("a", a_arr)
    _check_positive("b", b_arr)
    return _result(np.asarray(np.exp(betaln(a_arr, b_arr + f_arr) - betaln(a_arr, b_arr))))


# --- q_M: an existing type stays unobserved ------------------------------------------------


def _log_q(lam: FloatArray, lam_bar: FloatArray, gap: FloatArray, m: FloatArray) -> FloatArray:
    """log q_M without checks; gap = lam - lam_bar >= 0, computed by the caller."""
    lam, lam_bar, gap, m = np.broadcast_arrays(lam, lam_bar, gap, m)
    out = np.zeros(lam.shape)
    live = m > 0
    dead = live & (gap <= 0)
    series = live & ~dead & (lam_bar <= _SERIES_RATIO * lam)
    direct = live & ~dead & ~series
    out[dead] = -np.inf
    lo, go, mo = lam[direct], gap[direct], m[direct]
    out[direct] = (gammaln(go + mo) - gammaln(go)) - (gammaln(lo + mo) - gammaln(lo))
    e, lo, mo = lam_bar[series], lam[series], m[series]
    d1 = digamma(lo + mo) - digamma(lo)
    d2 = polygamma(1, lo + mo) - polygamma(1, lo)
    d3 = polygamma(2, lo + mo) - polygamma(2, lo)
    out[series] = e * (-d1 + e * (d2 / 2 - e * d3 / 6))
    return out


def log_q_M(lam: npt.ArrayLike, lam_bar: npt.ArrayLike, M: npt.ArrayLike) -> FloatArray:
    r"""Log probability that an existing type is unobserved in M observations.

    Parameters
    ----------
    lam : array_like
        :math:`\lambda > 0`.
    lam_bar : array_like
        :math:`\bar\lambda = \lambda / \bar w`, with :math:`0 < \bar\lambda \le \lambda`.
    M : array_like
        Number of observations, ``M >= 0``.

    Returns
    -------
    ndarray or float
        :math:`\log q_M`; 0 for ``M == 0``; ``-inf`` for :math:`\bar\lambda = \lambda` and
        ``M > 0`` (the limit; :math:`\Gamma(0)` is never evaluated).

    Raises
    ------
    ValueError
        If :math:`\bar\lambda \le 0` or :math:`\bar\lambda > \lambda`.

    Notes
    -----
    eq:rsdc-qN, with :math:`\theta_i \sim \mathrm{Beta}(\bar\lambda, \lambda - \bar\lambda)`:

    .. math:: q_M = \frac{\Gamma(\lambda)\,\Gamma(\lambda - \bar\lambda + M)}
                         {\Gamma(\lambda - \bar\lambda)\,\Gamma(\lambda + M)}
                  = \frac{(\lambda - \bar\lambda)_M}{(\lambda)_M}.
    """
    lam_arr, bar_arr, m_arr = _floats(lam, lam_bar, M)
    _check_positive("lam", lam_arr)
    _check_nonnegative("M", m_arr)
    if not np.all((bar_arr > 0) & (bar_arr <= lam_arr)):
        raise ValueError("lam_bar must satisfy 0 < lam_bar <= lam (a mean width w_bar >= 1)")
    return _result(_log_q(lam_arr, bar_arr, lam_arr - bar_arr, m_arr))


def q_M(lam: npt.ArrayLike, lam_bar: npt.ArrayLike, M: npt.ArrayLike) -> FloatArray:
    r"""Probability that an existing type is unobserved in M observations (eq:rsdc-qN).

    See :func:`log_q_M`; returns :math:`q_M = \exp(\log q_M)`, in [0, 1].
    """
    return _result(np.exp(np.asarray(log_q_M(lam, lam_bar, M))))


# --- posterior dials ----------------------------------------------------------------------


def _d3(rho: FloatArray, q: FloatArray | float) -> FloatArray:
    num = rho * q
    with np.errstate(invalid="ignore", divide="ignore"):
        out = np.where(rho >= 1, 1.0, num / (num + (1 - rho)))
    return np.asarray(out, dtype=float)


def posterior_dial_unobserved(rho: npt.ArrayLike, q_M: npt.ArrayLike) -> FloatArray:
    r"""Posterior existence dial of a type in no observation cube.

    Parameters
    ----------
    rho : array_like
        Prior dial :math:`\rho \in [0, 1]`.
    q_M : array_like
        :math:`q_M \in [0, 1]` (eq:rsdc-qN).

    Returns
    -------
    ndarray or float
        :math:`\rho q_M / (\rho q_M + 1 - \rho)`; 1 where ``rho == 1``, 0 where ``rho == 0``.

    Notes
    -----
    eq:rsdc-D3.
    """
    rho_arr, q_arr = _floats(rho, q_M)
    _check_unit("rho", rho_arr)
    _check_unit("q_M", q_arr)
    return _result(_d3(rho_arr, q_arr))


def _check_log_miss(log_miss: FloatArray) -> None:
    if not np.all(log_miss <= 0):
        raise ValueError("log_miss must be <= 0 (a log probability; -inf if uniquely observed)")


def posterior_dial_partial(rho: npt.ArrayLike, q_M: npt.ArrayLike,
                           log_miss: npt.ArrayLike) -> FloatArray:
    r"""Posterior existence dial of a type that may lie inside observation cubes.

    Parameters
    ----------
    rho : array_like
        Prior dial :math:`\rho \in [0, 1]`.
    q_M : array_like
        :math:`q_M \in [0, 1]`.
    log_miss : array_like
        :math:`\sum_{t:\, i \in B_t} \log(1 - 1/|B_t|)`: 0 for a type in no cube, ``-inf``
        for a uniquely observed type.

    Returns
    -------
    ndarray or float
        :math:`o + (1 - o)\,\rho_{\mathrm{unobs}}` with :math:`o = 1 - e^{\mathrm{log\_miss}}`,
        the probability that the type was observed at least once under the equal split.

    Notes
    -----
    The specification's section 5 **[choice]** under eq:rsdc-equalsplit; it reduces to 1 for
    a uniquely observed type and to eq:rsdc-D3 for a type in no cube.
    """
    rho_arr, q_arr, miss_arr = _floats(rho, q_M, log_miss)
    _check_unit("rho", rho_arr)
    _check_unit("q_M", q_arr)
    _check_log_miss(miss_arr)
    seen = -np.expm1(miss_arr)
    return _result(seen + (1 - seen) * _d3(rho_arr, q_arr))


def posterior_dial_partial_complement(rho: npt.ArrayLike, q_M: npt.ArrayLike,
                                      log_miss: npt.ArrayLike) -> FloatArray:
    r"""One minus :func:`posterior_dial_partial`, without cancellation.

    Returns
    -------
    ndarray or float
        :math:`e^{\mathrm{log\_miss}} (1 - \rho) / (\rho q_M + 1 - \rho)`, the factor of a
        forbidden type in eq:rsdc-genpost; accurate when the dial is close to 1.
    """
    rho_arr, q_arr, miss_arr = _floats(rho, q_M, log_miss)
    _check_unit("rho", rho_arr)
    _check_unit("q_M", q_arr)
    _check_log_miss(miss_arr)
    with np.errstate(invalid="ignore", divide="ignore"):
        absent = np.where(rho_arr >= 1, 0.0, (1 - rho_arr) / (rho_arr * q_arr + 1 - rho_arr))
    return _result(np.exp(miss_arr) * absent)


# --- the self-consistent mean width -------------------------------------------------------


class DialsNotConverged(ArithmeticError):
    """The mean-width iteration of rem:rsdc-selfconsistency did not converge."""


@dataclass(frozen=True, eq=False)
class Dials:
    r"""The solved posterior dials of groups of types at the self-consistent mean width.

    Attributes
    ----------
    w_bar : float
        Mean support width :math:`\bar w` (eq:rsdc-barm) at which the dials were evaluated.
    lam_bar : float
        :math:`\bar\lambda = \lambda / \bar w`.
    q_M : float
        eq:rsdc-qN at :math:`\bar\lambda` (1 when M = 0, 0 when degenerate).
    rho_unobs : float or ndarray
        eq:rsdc-D3: the dial of a type in no cube; per group when the prior is per group.
    rho_post : ndarray
        Posterior dial of each group (read-only).
    iterations : int
        Width updates performed (0 when M = 0).
    degenerate : bool
        True at the degenerate fixed point :math:`\bar w \le 1` (spec section 6).
    """

    w_bar: float
    lam_bar: float
    q_M: float
    rho_unobs: float | FloatArray
    rho_post: FloatArray
    iterations: int
    degenerate: bool


@dataclass(frozen=True)
class _Groups:
    """Validated group data and the width-independent parts of the iteration."""

    sizes: FloatArray
    rho: FloatArray
    seen: FloatArray     # o_g, probability observed at least once
    miss: FloatArray     # 1 - o_g
    seen_width: float    # sum_g sizes_g o_g
    miss_sizes: FloatArray   # sizes_g (1 - o_g)
    floor: float         # width with every unobserved dial at 0 (q_M = 0)
    w0: float            # K * rho0
    shared_rho: float | None   # the dial when all groups share it (the fast path)
    miss_total: float    # sum_g sizes_g (1 - o_g)


def _groups(sizes: npt.ArrayLike, log_miss: npt.ArrayLike, rho: npt.ArrayLike) -> _Groups:
    size_arr, miss_log, rho_arr = _floats(sizes, log_miss, rho)
    if size_arr.ndim != 1 or miss_log.shape != size_arr.shape:
        raise ValueError("sizes and log_miss must be 1-D arrays of the same length")
    if not np.all(np.isfinite(size_arr) & (size_arr >= 0)) or size_arr.sum() <= 0:
        raise ValueError("sizes must be finite, >= 0 and not all 0")
    _check_log_miss(miss_log)
    _check_unit("rho", rho_arr)
    rho_g = np.broadcast_to(rho_arr, size_arr.shape).astype(float)
    seen = -np.expm1(miss_log)
    miss = np.exp(miss_log)
    miss_sizes = size_arr * miss
    seen_width = float(size_arr @ seen)
    floor = seen_width + float(miss_sizes @ (rho_g >= 1))
    shared = float(rho_g[0]) if np.all(rho_g == rho_g[0]) else None
    return _Groups(size_arr, rho_g, seen, miss, seen_width, miss_sizes, floor,
                   float(size_arr @ rho_g), shared, float(miss_sizes.sum()))


def _log_q_scalar(lam: float, lam_bar: float, gap: float, m: float) -> float:
    """`_log_q` for one float each: the solver's inner loop, without array overhead."""
    if m == 0:
        return 0.0
    if gap <= 0:
        return -math.inf
    if lam_bar <= _SERIES_RATIO * lam:
        return float(_log_q(np.asarray(lam), np.asarray(lam_bar), np.asarray(gap),
                            np.asarray(m)))
    return (math.lgamma(gap + m) - math.lgamma(gap)) - (math.lgamma(lam + m) - math.lgamma(lam))


def _q_at(lam: float, w: float, m: float) -> float:
    """q_M at lam_bar = lam / w, with the limit 0 for w <= 1 (lam_bar >= lam)."""
    if w <= 1:
        return 0.0
    return math.exp(_log_q_scalar(lam, lam / w, lam * ((w - 1) / w), m))


def _unobserved_width(g: _Groups, q: float) -> float:
    """sum_g sizes_g (1 - o_g) rho_unobs_g at q_M = q."""
    if g.shared_rho is None:
        return float(g.miss_sizes @ _d3(g.rho, q))
    rho = g.shared_rho
    d3 = 1.0 if rho >= 1 else rho * q / (rho * q + (1 - rho))
    return g.miss_total * d3


def _collapsed(g: _Groups, w: float) -> bool:
    """At the degenerate fixed point: the width and its floor are (within the gap) <= 1."""
    return g.floor <= 1 + DEGENERATE_GAP and w <= 1 + DEGENERATE_GAP


def _dials(g: _Groups, lam: float, w: float, q: float, iterations: int,
           degenerate: bool) -> Dials:
    unobs = _d3(g.rho, q)
    post = g.seen + g.miss * unobs
    post.setflags(write=False)
    unobs_out: float | FloatArray = unobs if g.shared_rho is None else float(unobs[0])
    if isinstance(unobs_out, np.ndarray):
        unobs_out.setflags(write=False)
    return Dials(w, lam / w if w > 0 else math.inf, q, unobs_out, post, iterations, degenerate)


def solve_dials(sizes: npt.ArrayLike, log_miss: npt.ArrayLike, rho: npt.ArrayLike,
                lam: float, M: float, tol: float = 1e-12, max_iter: int = 200) -> Dials:
    r"""Posterior dials at the self-consistent mean support width, over groups of types.

    Parameters
    ----------
    sizes : array_like, shape (G,)
        Number of types in each group (a float; up to :math:`2^{80}` and beyond).
    log_miss : array_like, shape (G,)
        Per group, :math:`\sum_{t:\, i \in B_t} \log(1 - 1/|B_t|)` for its types: ``-inf``
        for a uniquely observed type, 0 for types in no cube.
    rho : float or array_like, shape (G,)
        Prior dials.
    lam : float
        :math:`\lambda > 0`.
    M : float
        Number of observations, ``M >= 0``.
    tol : float
        Stop when :math:`|\bar w^{(k+1)} - \bar w^{(k)}| \le \mathrm{tol}\,\bar w^{(k+1)}`.
    max_iter : int
        Most width updates before :class:`DialsNotConverged`.

    Returns
    -------
    Dials

    Raises
    ------
    DialsNotConverged
        After `max_iter` updates without convergence.

    Notes
    -----
    rem:rsdc-selfconsistency and eq:rsdc-barm: start from :math:`\bar w^{(0)} = K \rho_0`
    (:math:`K = \sum_g` sizes, :math:`\rho_0` the size-weighted mean prior dial) and iterate
    :math:`\bar\lambda = \lambda/\bar w`, :math:`q_M` (eq:rsdc-qN), the dials
    (eq:rsdc-D3 and :func:`posterior_dial_partial`), :math:`\bar w = \sum_g
    \mathrm{sizes}_g \rho^{\mathrm{post}}_g`. The map is increasing in :math:`\bar w`, so the
    iterates are monotone. The degenerate fixed point of the specification's section 6 — the
    width collapses onto a floor :math:`\le 1`, so :math:`\bar\lambda \to \lambda` and
    :math:`q_M \to 0` — is reported with ``degenerate=True`` once the width is within
    :data:`DEGENERATE_GAP` of 1; :math:`\Gamma(0)` is never evaluated. With ``M == 0`` the
    dials are the prior.

    When the floor is 1 (one uniquely observed type and nothing else), the slope of the map
    at :math:`\bar w = 1` is :math:`C = \lambda\Gamma(M)/(\lambda)_M \sum_g
    \mathrm{sizes}_g (1 - o_g) \rho_g / (1 - \rho_g)`: :math:`C < 1` lets the width
    collapse (``degenerate=True``), :math:`C > 1` keeps it away from 1, and at :math:`C = 1`
    (e.g. K = 3, :math:`\lambda = 1`, M = 2, :math:`\rho = 1/2`) the iterates approach 1
    like 1/k and :class:`DialsNotConverged` is raised. Near such points convergence is slow
    (hundreds of iterations); the exact sums of :mod:`golsc_rules.inductive.exact` are cheap
    there, since it happens in small languages.
    """
    g = _groups(sizes, log_miss, rho)
    lam_f, m_f = float(lam), float(M)
    if not (math.isfinite(lam_f) and lam_f > 0):
        raise ValueError(f"lam must be a finite number > 0, got {lam!r}")
    if not (math.isfinite(m_f) and m_f >= 0):
        raise ValueError(f"M must be finite and >= 0, got {M!r}")
    if max_iter < 1:
        raise ValueError(f"max_iter must be >= 1, got {max_iter}")
    if m_f == 0:
        return _dials(g, lam_f, g.w0, 1.0, 0, False)
    w = w_prev = g.w0
    if _collapsed(g, w):
        return _dials(g, lam_f, g.floor, 0.0, 0, True)
    for it in range(1, max_iter + 1):
        q = _q_at(lam_f, w, m_f)
        w_new = g.seen_width + _unobserved_width(g, q)
        if _collapsed(g, w_new):
            return _dials(g, lam_f, g.floor, 0.0, it, True)
        if abs(w_new - w) <= tol * w_new:
            return _dials(g, lam_f, w, q, it, False)
        w_prev, w = w, w_new
    raise DialsNotConverged(
        f"mean support width did not converge in {max_iter} iterations "
        f"(last two widths {w_prev!r}, {w!r}; tol {tol})")
