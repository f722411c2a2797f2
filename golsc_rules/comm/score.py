"""`golsc-rules score`: what the semantic encoder sees for one vehicle of a round.

Per hypothesis (rule x subject): the prior and posterior probability of activation (no
evidence; the vehicle's whole view), their entropy terms c (1 - c) and the marginal probability
of the view (mean width and, where cheap, exact); each candidate atom's gain per bit at the
first greedy step; the chosen message with its gamma_s (`eq:semantic-entropy-reduction`,
unweighted, never clipped), its length in bits and its uplink selection rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from golsc_rules.comm import encoder as enc
from golsc_rules.comm.fusion import fuse
from golsc_rules.comm.message import as_lit, atom_text, code_for, sort_key
from golsc_rules.comm.round import Context, leaves, proved_by, select_uplink
from golsc_rules.inductive.content import semantic_entropy
from golsc_rules.inductive.model import Evidence, score_rule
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


def score_vehicle(ctx: Context, rnd: Round, vehicle: str, k: int, options: enc.Options
                  ) -> ScoreReport:
    vocab = ctx.vocab
    knowledge = sorted(dict.fromkeys(as_lit(f) for f in rnd.view(vehicle)), key=sort_key)
    scorer = enc.Scorer(ctx.models, vocab, knowledge, proved_by(ctx, knowledge), options,
                        ctx.cache, lambda atoms: proved_by(ctx, atoms), vehicle)
    ev0 = Evidence(scorer.entities, {})
    ev = Evidence(scorer.entities, enc.evidence_values(knowledge, vocab))
    hyps = []
    for m in scorer.models:
        subjects = scorer.subjects[m.rule_id]
        before = score_rule(m, ev0, options.prior, subjects, ctx.cache)
        after = score_rule(m, ev, options.prior, subjects, ctx.cache, exact=True)
        for i, s in enumerate(subjects):
            hyps.append(HypothesisScore(m.rule_id, s, m.weight,
                                        float(scorer._value(before)[i]),
                                        float(scorer._value(after)[i]),
                                        after.log_c_mean_width, after.log_c_exact))
    hyps.sort(key=lambda h: (-h.relevance, h.rule_id, h.subject))
    code = code_for(vocab, len(rnd.entities))
    loss = {r: scorer.rule_loss(r, c) for r, c in scorer.beliefs([]).items()}
    gains = [(atom_text(a), enc._gain(scorer, enc.Unit((a,)), [], set(), loss, code))
             for a in knowledge]
    sel = select_uplink(ctx, knowledge, "semantic", k, "", code, options, vehicle)
    full = ctx.engine.closure(list(fuse(ctx.engine, rnd.sources()).facts))
    relevant = set()
    for d in full.atoms():
        relevant |= leaves(full, d)
    rel = [a for a in knowledge if a in relevant]
    sent = set(sel.atoms)
    sr = sum(1 for a in rel if a in sent) / len(rel) if rel else None
    prior_c = np.array([h.prior for h in hyps])
    post_c = np.array([_belief(scorer, sel.atoms, h) for h in hyps]) if hyps else prior_c
    gamma = float(semantic_entropy(prior_c) - semantic_entropy(post_c)) if hyps else 0.0
    return ScoreReport(vehicle, k, options, tuple(hyps), tuple(gains),
                       tuple(atom_text(a) for a in sel.atoms), sel.bits, gamma, sr)


def _belief(scorer: enc.Scorer, atoms: tuple, h: HypothesisScore) -> float:
    key = (tuple(atoms), h.rule_id)
    cache = scorer.__dict__.setdefault("_beliefs", {})
    if key not in cache:
        i = next(j for j, m in enumerate(scorer.models) if m.rule_id == h.rule_id)
        cache[key] = scorer.beliefs(list(atoms), [i])[h.rule_id]
    return float(cache[key][scorer.subjects[h.rule_id].index(h.subject)])
