"""The inductive-probability engine: the random-support Dirichlet-Categorical model.

numpy and scipy only (no z3, no printing). The five reference functions of the specification
are importable from here; the grouped model of a rule's local language is in `model`.
"""

from golsc_rules.inductive.carnap import log_state_description
from golsc_rules.inductive.support import (
    generalization_prior_beta,
    generalization_prior_fixed,
    posterior_dial_unobserved,
    q_M,
)

__all__ = [
    "generalization_prior_beta",
    "generalization_prior_fixed",
    "log_state_description",
    "posterior_dial_unobserved",
    "q_M",
]
