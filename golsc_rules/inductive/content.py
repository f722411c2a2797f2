"""Carnap's content measure, the semantic content entropy and its reduction by evidence.

Pure, vectorised functions for the paper's section 'Inductive Probabilities and Semantic
Content Information' (eq:absolute-content, eq:conditional-content,
eq:semantic-content-entropy, eq:conditional-semantic-content-entropy,
eq:semantic-entropy-reduction). Nothing is clipped: an entropy reduction can be negative.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from golsc_rules.inductive.carnap import FloatArray

__all__ = ["cont", "gamma_s", "semantic_entropy"]


def _result(x: FloatArray) -> Any:
    """A scalar for 0-d input and the array otherwise, as scipy.stats does."""
    return x[()] if x.ndim == 0 else x


def _probabilities(name: str, c: npt.ArrayLike) -> FloatArray:
    arr = np.asarray(c, dtype=float)
    if not np.all((arr >= 0) & (arr <= 1)):
        raise ValueError(f"{name} must be probabilities in [0, 1]")
    return arr


def _weights(weights: npt.ArrayLike | None) -> FloatArray | float:
    if weights is None:
        return 1.0
    arr = np.asarray(weights, dtype=float)
    if not np.all(np.isfinite(arr) & (arr >= 0)):
        raise ValueError("weights must be finite and >= 0")
    return arr


def cont(c: npt.ArrayLike) -> FloatArray:
    r"""Content information of statements with probability c.

    Parameters
    ----------
    c : array_like
        :math:`c(\varphi)`, or :math:`c(\varphi \mid e)` for the conditional content.

    Returns
    -------
    ndarray or float
        :math:`\operatorname{cont} = 1 - c`.

    Notes
    -----
    eq:absolute-content and eq:conditional-content.
    """
    return _result(1.0 - _probabilities("c", c))


def _entropy(c: FloatArray, w: FloatArray | float) -> FloatArray:
    return np.asarray(np.sum(w * c * (1.0 - c), axis=-1))


def semantic_entropy(c: npt.ArrayLike, weights: npt.ArrayLike | None = None) -> FloatArray:
    r"""Semantic content entropy of a set of hypotheses.

    Parameters
    ----------
    c : array_like, shape (..., L)
        Probabilities of the L hypotheses (prior, or conditional on evidence); leading axes
        batch, e.g. one row per candidate message.
    weights : array_like, shape (L,), optional
        Non-negative weight of each hypothesis; 1 by default.

    Returns
    -------
    ndarray or float
        :math:`\mathrm H_s = \sum_i w_i\, c_i\, (1 - c_i)`, summed over the last axis.

    Notes
    -----
    eq:semantic-content-entropy (``weights=None``) and, given probabilities conditional on
    e, eq:conditional-semantic-content-entropy. A Gini-type entropy: largest at c = 1/2.
    """
    arr = np.atleast_1d(_probabilities("c", c))
    return _result(_entropy(arr, _weights(weights)))


def gamma_s(c_prior: npt.ArrayLike, c_post: npt.ArrayLike,
            weights: npt.ArrayLike | None = None) -> FloatArray:
    r"""Semantic entropy reduction produced by evidence.

    Parameters
    ----------
    c_prior : array_like, shape (..., L)
        :math:`c(\varphi_i)`.
    c_post : array_like, shape (..., L)
        :math:`c(\varphi_i \mid e)`; broadcast against `c_prior`.
    weights : array_like, shape (L,), optional
        As in :func:`semantic_entropy`.

    Returns
    -------
    ndarray or float
        :math:`\gamma_s = \mathrm H_s(\boldsymbol\varphi) - \mathrm H_s(\boldsymbol\varphi
        \mid e)`; negative when the evidence moves probabilities towards 1/2. Never clipped.

    Notes
    -----
    eq:semantic-entropy-reduction.
    """
    prior = np.atleast_1d(_probabilities("c_prior", c_prior))
    post = np.atleast_1d(_probabilities("c_post", c_post))
    w = _weights(weights)
    return _result(_entropy(prior, w) - _entropy(post, w))
