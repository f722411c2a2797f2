"""One communication round without a simulator: uplink, fusion, closure, downlink, local closure.

Every vehicle sends up to k atoms of its view; the roadside unit fuses them with its own facts
(`comm.fusion`, the safety-first disagreement policy), computes the closure d_R, and sends each
vehicle up to k of d_R's duties that name it; each vehicle closes its view and what it received
(d_L = Cn(y_n + d_n + rules), the received duties taken as given). The report says, per
vehicle, the duties it holds, the full-information duties it lacks and which dropped atoms
(uplink or downlink) would have given each, and the selection rates: uplink-relevant atoms are
the view's atoms in the derivation of a duty of the full-information closure; downlink-relevant
atoms are the full-information duties about the vehicle (its first argument) that d_R holds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from golsc_rules.closure.engine import GIVEN, Closure, Engine, compile_program
from golsc_rules.comm import encoder as enc
from golsc_rules.comm.fusion import Fusion, Resolution, fuse
from golsc_rules.comm.message import Code, as_lit, atom_text, code_for, sort_key
from golsc_rules.inductive.hypotheses import RuleModel, duty_weight, rule_models
from golsc_rules.inductive.model import Evidence, WmcCache, score_rule
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.formula import Atom
from golsc_rules.ir.program import Kind, Lit, restrict
from golsc_rules.ir.rounds import Round
from golsc_rules.ir.vocabulary import Vocabulary

OTHER_WEIGHT = 0.25  # [choice] weight of a duty that names the vehicle but binds another


@dataclass(frozen=True)
class Context:
    """What every round over one corpus shares: the engine, the rule models, caches."""

    vocab: Vocabulary
    engine: Engine
    models: tuple[RuleModel, ...]
    sort_preds: frozenset[str]
    premises: frozenset[str]
    cache: WmcCache = field(default_factory=WmcCache, compare=False)

    def model(self, rule_id: str) -> RuleModel | None:
        return next((m for m in self.models if m.rule_id == rule_id), None)


def make_context(corpus: Corpus) -> Context:
    """The context of a corpus: its rules compiled once, with their rule models."""
    return context_for(compile_program(corpus), corpus.vocabulary)


def context_for(engine: Engine, vocab: Vocabulary) -> Context:
    """The context of a compiled program over a vocabulary (a corpus, or generated rules)."""
    return Context(vocab, engine, rule_models(engine.program, vocab), enc.sort_predicates(vocab),
                   frozenset(enc.premise_names(engine.program)))


@dataclass(frozen=True)
class Need:
    """An atom a missing duty needed, on which link it was dropped, and who had it."""

    atom: str
    link: str  # "uplink" (a vehicle did not send it) or "downlink" (the rsu did not)
    source: str


@dataclass(frozen=True)
class VehicleReport:
    name: str
    uplink: tuple[str, ...]
    downlink: tuple[str, ...]
    holds: tuple[str, ...]
    missing: tuple[str, ...]
    needs: tuple[tuple[str, tuple[Need, ...]], ...]
    ul_sr: float | None
    dl_sr: float | None
    ul_bits: int
    dl_bits: int
    ul_relevant: int
    dl_relevant: int

    @property
    def bits(self) -> int:
        return self.ul_bits + self.dl_bits


@dataclass(frozen=True)
class RoundReport:
    path: str
    strategy: str
    budget: int | None
    seed: int
    options: enc.Options
    vehicles: tuple[VehicleReport, ...]
    full_duties: tuple[str, ...]
    rsu_duties: tuple[str, ...]
    disagreements: tuple[str, ...]


def leaves(closure: Closure, atom: Lit, seen: set[Lit] | None = None) -> set[Lit]:
    """The observable facts at the leaves of an atom's derivation (through derived premises)."""
    seen = seen if seen is not None else set()
    d = closure.derivation(atom)
    out: set[Lit] = set()
    if d is None or atom in seen:
        return out
    seen.add(atom)
    for p in d.premises:
        if p.kind is Kind.DERIVED:
            out |= leaves(closure, p, seen)
        else:
            out.add(p)
    return out


def full_information(ctx: Context, rnd: Round) -> tuple[Fusion, Closure, set[Lit]]:
    """The fused views, their closure, and the uplink-relevant atoms: the observable leaves of
    the derivations of every duty the closure holds."""
    fusion = fuse(ctx.engine, rnd.sources())
    full = ctx.engine.closure(list(fusion.facts))
    relevant: set[Lit] = set()
    for d in full.atoms():
        relevant |= leaves(full, d)
    return fusion, full, relevant


def selection_rate(relevant: Sequence[Lit], chosen: set[Lit]) -> float | None:
    """SR: the share of the relevant atoms that were chosen; None when none is relevant."""
    return sum(1 for a in relevant if a in chosen) / len(relevant) if relevant else None


def _ground(atom: Lit) -> GroundLiteral:
    return GroundLiteral(Atom(atom.pred, atom.args), atom.kind is Kind.REPORTED_FALSE)


def uplink_scorer(ctx: Context, knowledge: Sequence[Lit], options: enc.Options,
                  sender: str | None = None) -> enc.Scorer:
    """The hypotheses of a sender's view, with deduction on the messages (`Prover`)."""
    cands = sorted(dict.fromkeys(knowledge), key=sort_key)
    prover = Prover(ctx, cands)  # the view's own closure too: the same, over fewer clauses
    return enc.Scorer(ctx.models, ctx.vocab, cands, prover(cands), options, ctx.cache, prover,
                      sender)


def select_uplink(ctx: Context, knowledge: Sequence[Lit], strategy: str, k: int | None,
                  seed: str, code: Code, options: enc.Options, sender: str | None = None,
                  scorer: enc.Scorer | None = None) -> enc.Selection:
    """A vehicle's uplink message under a strategy (`scorer`: one made for this view)."""
    cands = sorted(dict.fromkeys(knowledge), key=sort_key)
    plain = _baseline(ctx, cands, strategy, k, seed, code)
    if plain is not None or k is None:
        return plain or enc.Selection((), 0)
    scorer = scorer or uplink_scorer(ctx, cands, options, sender)
    units = enc.bundles(ctx.engine.program, cands, ctx.sort_preds) if options.bundles else ()
    return enc.greedy(scorer, cands, units, k, code)


def _baseline(ctx: Context, cands: Sequence[Lit], strategy: str, k: int | None, seed: str,
              code: Code) -> enc.Selection | None:
    """The message of `none`, `full`, `uniform` and `premise` (and of any strategy when the
    budget holds every candidate); None for the semantic encoder to choose."""
    if strategy == "none" or k == 0 or not cands:
        return enc.Selection((), 0)
    if strategy == "full" or k is None or k >= len(cands):
        return enc.Selection(tuple(cands), code.length(list(cands)))
    if strategy == "uniform":
        atoms = enc.random_pick(cands, k, seed)
    elif strategy == "premise":
        atoms = enc.premise_pick(cands, k, seed, set(ctx.premises))
    else:
        return None
    return enc.Selection(atoms, code.length(list(atoms)))


class Prover:
    """What a message drawn from one sender's knowledge proves: rule id -> the arguments of
    the duties it derives, from closures over the program restricted to the
    clauses that can fire on atoms of those names (`ir.program.restrict`), the same closures
    at a fraction of the cost."""

    def __init__(self, ctx: Context, knowledge: Sequence[Lit]) -> None:
        self.engine = Engine(restrict(ctx.engine.program, {a.name for a in knowledge}),
                             ctx.vocab)

    def __call__(self, atoms: Sequence[Lit]) -> dict[str, set[tuple[str, ...]]]:
        return self.engine.closure(list(atoms)).heads_by_rule()


def select_downlink(ctx: Context, rsu: Closure, vehicle: str, uplink: Sequence[Lit],
                    strategy: str, k: int | None, seed: str, code: Code, options: enc.Options
                    ) -> enc.Selection:
    """The roadside unit's message to one vehicle: duties of d_R that name it."""
    cands = [a for a in rsu.atoms() if vehicle in a.args]
    plain = _baseline(ctx, cands, strategy, k, seed, code)
    if plain is not None or k is None:
        return plain or enc.Selection((), 0)
    gains = _downlink_gains(ctx, rsu, vehicle, uplink, cands, code, options)
    order = sorted(range(len(cands)), key=lambda i: (-gains[i], sort_key(cands[i])))[:k]
    atoms = tuple(cands[i] for i in order)
    steps = tuple(enc.Step((cands[i],), None, gains[i], code.bits(cands[i])) for i in order)
    return enc.Selection(atoms, code.length(list(atoms)), steps)


def _downlink_gains(ctx: Context, rsu: Closure, vehicle: str, uplink: Sequence[Lit],
                    cands: Sequence[Lit], code: Code, options: enc.Options) -> list[float]:
    """Gain per bit of sending each duty: the receiver's belief b_d is 1 where its own uplink
    proves the duty, else the model's activation of the deriving rule for the duty's subject
    on that uplink; sending makes it 1 (distortion: w_d (1 - b_d); gamma-s: b_d (1 - b_d))."""
    local = ctx.engine.closure(list(uplink))
    values = enc.evidence_values(list(uplink), ctx.vocab)
    ents = tuple(sorted({x for a in uplink for x in a.args} | {x for a in cands for x in a.args}))
    ev = Evidence(ents, values)
    out = []
    for d in cands:
        deriv = rsu.derivation(d)
        model = ctx.model(deriv.rule_id) if deriv is not None and deriv.rule_id != GIVEN else None
        if d in local:
            b = 1.0
        elif model is None:
            b = 0.0
        else:
            b = float(score_rule(model, ev, options.prior, (d.args[0],), ctx.cache).activation[0])
        w = duty_weight(d.pred) * (1.0 if d.args[0] == vehicle else OTHER_WEIGHT)
        gain = w * b * (1.0 - b) if options.objective == "gamma-s" else w * (1.0 - b)
        out.append(gain / code.bits(d))
    return out


def run_round(ctx: Context, rnd: Round, strategy: str, k: int | None, seed: int = 0,
              options: enc.Options | None = None) -> RoundReport:
    """The round: uplinks, fusion at the roadside unit, closure, downlinks, local closures."""
    options = options or enc.Options()
    if strategy not in enc.STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}")
    code = code_for(ctx.vocab, len(rnd.entities))
    full_fusion, full, relevant_ul = full_information(ctx, rnd)
    knowledge = {v: [as_lit(f) for f in rnd.view(v)] for v in rnd.vehicles}
    uplinks = {v: select_uplink(ctx, knowledge[v], strategy, k, f"{seed}:{v}:up", code, options,
                                v) for v in rnd.vehicles}
    sources: list[tuple[str, Sequence[GroundLiteral]]] = [
        (v, [_ground(a) for a in uplinks[v].atoms]) for v in rnd.vehicles]
    if rnd.rsu:
        sources.append(("rsu", rnd.rsu_view()))
    fused = fuse(ctx.engine, sources)
    rsu = ctx.engine.closure(list(fused.facts))
    reports = []
    for v in rnd.vehicles:
        down = select_downlink(ctx, rsu, v, uplinks[v].atoms, strategy, k, f"{seed}:{v}:down",
                               code, options)
        reports.append(_vehicle_report(ctx, v, knowledge, uplinks, down, rsu, full,
                                       relevant_ul))
    return RoundReport(rnd.path, strategy, k, seed, options, tuple(reports),
                       tuple(atom_text(a) for a in full.atoms()),
                       tuple(atom_text(a) for a in rsu.atoms()),
                       tuple(_disagreement_text(r) for r in full_fusion.disagreements))


def _disagreement_text(res: Resolution) -> str:
    return f"kept {res.kept}, dropped {', '.join(map(str, res.dropped))}: {res.reason}"


def _vehicle_report(ctx: Context, v: str, knowledge: dict[str, list[Lit]],
                    uplinks: dict[str, enc.Selection], down: enc.Selection, rsu: Closure,
                    full: Closure, relevant_ul: set[Lit]) -> VehicleReport:
    local = ctx.engine.closure(knowledge[v] + list(down.atoms))
    holds = [a for a in local.atoms() if a.args[:1] == (v,)]
    full_v = [a for a in full.atoms() if a.args[:1] == (v,)]
    held = set(holds)
    missing = [a for a in full_v if a not in held]
    rel_ul = [a for a in dict.fromkeys(knowledge[v]) if a in relevant_ul]
    ul_sr = selection_rate(rel_ul, set(uplinks[v].atoms))
    rel_dl = [a for a in full_v if a in rsu]
    dl_sr = selection_rate(rel_dl, set(down.atoms))
    needs = tuple((atom_text(m), _needs(m, v, knowledge, uplinks, rsu, full))
                  for m in missing)
    return VehicleReport(v, tuple(atom_text(a) for a in uplinks[v].atoms),
                         tuple(atom_text(a) for a in down.atoms),
                         tuple(atom_text(a) for a in holds), tuple(atom_text(a) for a in missing),
                         needs, ul_sr, dl_sr, uplinks[v].bits, down.bits, len(rel_ul),
                         len(rel_dl))


def _needs(duty: Lit, v: str, knowledge: dict[str, list[Lit]], uplinks: dict[str, enc.Selection],
           rsu: Closure, full: Closure) -> tuple[Need, ...]:
    """Which dropped atoms would have given the vehicle the duty: the duty itself on the
    downlink when the roadside unit derived it; else each leaf of its derivation that no
    vehicle sent (the roadside unit derives from what it receives; downlinks carry duties, not
    facts, so a leaf the vehicle holds itself counts too when the rest is elsewhere)."""
    if duty in rsu:
        return (Need(atom_text(duty), "downlink", "rsu"),)
    out = []
    sent = {a for sel in uplinks.values() for a in sel.atoms}
    for leaf in sorted(leaves(full, duty) - sent, key=sort_key):
        holders = [u for u in knowledge if leaf in set(knowledge[u])]
        if holders:  # (a leaf no vehicle holds is the roadside unit's own fact: not dropped)
            first = v if v in holders else holders[0]
            out.append(Need(atom_text(leaf), "uplink", first))
    return tuple(out)
