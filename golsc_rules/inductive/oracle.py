"""The full-enumeration oracle of a rule's activation: every one of the 2^T Q-types, one by one.

For tests and benchmarks only (small T): it computes what `model.score_rule` computes on
grouped types, without grouping (the symmetric prior).
"""

from __future__ import annotations

import itertools

import numpy as np

from golsc_rules.inductive.hypotheses import RuleModel
from golsc_rules.inductive.language import observation_cubes
from golsc_rules.inductive.model import Evidence, Prior
from golsc_rules.inductive.support import solve_dials

MAX_T = 14  # [slots] 2^14 types


def enumerated_activation(m: RuleModel, ev: Evidence, prior: Prior, subject: str) -> float:
    """c(rule m fires for subject | ev), type by type."""
    T = m.language.T
    if T > MAX_T:
        raise ValueError(f"the oracle enumerates 2^T types: T = {T} > {MAX_T}")
    keys, cubes = observation_cubes(m.language, ev.entities, ev.values)
    types = np.array(list(itertools.product([False, True], repeat=T)), dtype=bool)
    inside = np.ones((len(types), len(cubes)), dtype=bool)
    for t, c in enumerate(cubes):
        for s, v in c:
            inside[:, t] &= types[:, s] == v
    sizes = np.array([2.0 ** (T - len(c)) for c in cubes])
    with np.errstate(divide="ignore"):
        log_keep = np.log1p(-1.0 / sizes)
    finite = np.isfinite(log_keep)
    log_miss = inside[:, finite].astype(float) @ log_keep[finite]
    log_miss[inside[:, ~finite].any(axis=1)] = -np.inf
    dials = solve_dials(np.ones(len(types)), log_miss, prior.rho0, prior.lam, len(keys))
    soft = inside.astype(float) @ (1.0 / sizes)
    theta = dials.rho_post * (soft + dials.lam_bar)
    sat = np.zeros(len(types), dtype=bool)
    for term in m.terms:
        ok = np.ones(len(types), dtype=bool)
        for s, v in term.body:
            ok &= types[:, s] == v
        for e in term.exceptions:
            hit = np.ones(len(types), dtype=bool)
            for s, v in e:
                hit &= types[:, s] == v
            ok &= ~hit
        sat |= ok
    log_none = 0.0
    for t, key in enumerate(keys):
        if key[0] == subject:
            p = theta[inside[:, t] & sat].sum() / theta[inside[:, t]].sum()
            log_none += float(np.log1p(-p)) if p < 1 else -np.inf
    return float(-np.expm1(log_none))
