"""`golsc-rules score`: what the semantic encoder sees for one vehicle of a round.

Per hypothesis (rule x subject, or rule x subject x x2 for the per-duty hypotheses of a rule
whose duty names both road users): the prior and posterior probability of activation (no
evidence; the vehicle's whole view), their entropy terms c (1 - c) and the marginal probability
of the view (mean width and, where cheap, exact); each candidate atom's gain per bit at the
first greedy step; the chosen message with its gamma_s (`eq:semantic-entropy-reduction`,
unweighted, never clipped), its length in bits and its uplink selection rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from golsc_rules.comm import encoder as enc
from golsc_rules.comm.message import as_lit, atom_text, code_for, sort_key
from golsc_rules.comm.round import (
    Context,
    full_information,
    select_uplink,
    selection_rate,
    uplink_scorer,
)
from golsc_rules.inductive.content import semantic_entropy
from golsc_rules.inductive.model import Evidence, pair_activation, score_rule
from golsc_rules.ir.rounds import Round


@dataclass(frozen=True)
class HypothesisScore:
    rule_id: str
    subject: str
    weight: float
    prior: float
    posterior: float
    log_c_mean_width: float
    log_c_exact: float | None
    other: str | None = None  # x2 of a per-duty hypothesis (``MustYield(subject, other)``)

    @property
    def relevance(self) -> float:
        return self.weight * abs(self.posterior - self.prior)


@dataclass(frozen=True)
class ScoreReport:
    vehicle: str
    budget: int
    options: enc.Options
    hypotheses: tuple[HypothesisScore, ...]  # most relevant first
    gains: tuple[tuple[str, float], ...]  # candidate atom, gain per bit (first step)
    message: tuple[str, ...]
    bits: int
    gamma_s: float
    ul_sr: float | None
    unscored: tuple[str, ...] = ()  # rules whose dials did not converge


def score_vehicle(ctx: Context, rnd: Round, vehicle: str, k: int, options: enc.Options
                  ) -> ScoreReport:
    vocab = ctx.vocab
    knowledge = sorted(dict.fromkeys(as_lit(f) for f in rnd.view(vehicle)), key=sort_key)
    scorer = uplink_scorer(ctx, knowledge, options, vehicle)
    ev0 = Evidence(scorer.entities, {})
    ev = Evidence(scorer.entities, enc.evidence_values(knowledge, vocab))
    hyps = []
    for m in scorer.models:
        subjects = scorer.subjects[m.rule_id]
        before = score_rule(m, ev0, options.prior, subjects, ctx.cache)
        after = score_rule(m, ev, options.prior, subjects, ctx.cache, exact=True)
        if scorer.pairwise[m.rule_id]:
            c0 = pair_activation(m, ev0, options.prior, subjects, ctx.cache).ravel()
            c1 = pair_activation(m, ev, options.prior, subjects, ctx.cache).ravel()
        else:
            c0, c1 = scorer._value(before), scorer._value(after)
        for i, h in enumerate(scorer.hypotheses[m.rule_id]):
            if len(h) == 2 and h[0] == h[1]:
                continue  # no pair (s, s)
            hyps.append(HypothesisScore(m.rule_id, h[0], m.weight, float(c0[i]), float(c1[i]),
                                        after.log_c_mean_width, after.log_c_exact,
                                        h[1] if len(h) == 2 else None))
    hyps.sort(key=lambda h: (-h.relevance, h.rule_id, h.subject, h.other or ""))
    code = code_for(vocab, len(rnd.entities))
    loss = {r: scorer.rule_loss(r, c) for r, c in scorer.beliefs([]).items()}
    gains = [(atom_text(a), enc._gain(scorer, enc.Unit((a,)), [], set(), loss, code))
             for a in knowledge]
    sel = select_uplink(ctx, knowledge, "semantic", k, "", code, options, vehicle, scorer)
    _, _, relevant = full_information(ctx, rnd)
    sr = selection_rate([a for a in knowledge if a in relevant], set(sel.atoms))
    prior_c = np.array([h.prior for h in hyps])
    sent = scorer.beliefs(list(sel.atoms))
    post_c = np.array([sent[h.rule_id][scorer.hypotheses[h.rule_id].index(
        (h.subject,) if h.other is None else (h.subject, h.other))] for h in hyps]) \
        if hyps else prior_c
    gamma = float(semantic_entropy(prior_c) - semantic_entropy(post_c)) if hyps else 0.0
    return ScoreReport(vehicle, k, options, tuple(hyps), tuple(gains),
                       tuple(atom_text(a) for a in sel.atoms), sel.bits, gamma, sr,
                       sel.unscored)
