"""`golsc-rules score`, `round` and `calibrate`: the semantic encoder and one round, for researchers."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from golsc_rules.cli.common import (
    EXIT_USAGE,
    ExtendRulesOpt,
    ExtendVocabOpt,
    RulesOpt,
    VocabOpt,
    load_corpus_or_exit,
    load_round_or_exit,
    plural,
    print_diagnostics,
)
from golsc_rules.errors import GolscError


class Fmt(str, Enum):
    text = "text"
    json = "json"


class Strategy(str, Enum):
    semantic = "semantic"
    uniform = "uniform"
    premise = "premise"
    full = "full"
    none = "none"


class Objective(str, Enum):
    distortion = "distortion"
    shortfall = "shortfall"
    gamma_s = "gamma-s"


class PriorName(str, Enum):
    symmetric = "symmetric"
    calibrated = "calibrated"
    sceptical = "sceptical"


class Granularity(str, Enum):
    duty = "duty"
    subject = "subject"


class Family(str, Enum):
    activation = "activation"
    generalization = "generalization"


BudgetOpt = Annotated[int, typer.Option("--budget", "-k", min=0,
                                        help="Atoms per message (the paper's k).")]
ObjectiveOpt = Annotated[Objective, typer.Option("--objective", help="The semantic encoder's "
                                                 "objective.")]
PriorOpt = Annotated[PriorName, typer.Option("--prior", help="Prior over Q-types.")]
PriorsOpt = Annotated[Optional[Path], typer.Option(
    "--priors", help="A priors file for --prior calibrated (default: the bundled "
    "corpus/vocab/priors.json).", show_default=False)]
FamilyOpt = Annotated[Family, typer.Option("--family", help="Hypothesis family.")]
GranularityOpt = Annotated[Granularity, typer.Option(
    "--granularity", help="A hypothesis per duty atom (rule, subject and the other road user "
    "its duty names) or per subject (rule and subject).")]
FormatOpt = Annotated[Fmt, typer.Option("--format", help="Output format.")]


def register(app: typer.Typer) -> None:
    app.command("score")(score)
    app.command("round")(round_)
    app.command("calibrate")(calibrate)


def _options(objective: Objective, prior: PriorName, priors: Optional[Path], family: Family,
             granularity: Granularity) -> Any:
    from golsc_rules.comm.calibrate import load_priors
    from golsc_rules.comm.encoder import Options
    from golsc_rules.inductive.model import Prior, sceptical_prior
    from golsc_rules.resources import corpus_dir

    p = sceptical_prior() if prior is PriorName.sceptical else Prior()
    if prior is PriorName.calibrated:
        path = priors or corpus_dir() / "vocab" / "priors.json"
        try:
            p = load_priors(path)
        except (OSError, ValueError, json.JSONDecodeError) as exc:
            typer.echo(f"error: cannot read the priors {path}: {exc}", err=True)
            typer.echo("  help: make one with `golsc-rules calibrate ROUNDS... -o priors.json`",
                       err=True)
            raise typer.Exit(EXIT_USAGE) from None
    return Options(objective.value, family.value, p, granularity=granularity.value)


def _sr(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}%"


def score(round_file: Annotated[Path, typer.Argument(help="A round file (JSON).")],
          vehicle: Annotated[Optional[str], typer.Option(
              "--for", help="The sending vehicle (default: the first view).")] = None,
          budget: BudgetOpt = 25, objective: ObjectiveOpt = Objective.shortfall,
          prior: PriorOpt = PriorName.symmetric, priors: PriorsOpt = None,
          family: FamilyOpt = Family.activation,
          granularity: GranularityOpt = Granularity.duty, output_format: FormatOpt = Fmt.text,
          top: Annotated[int, typer.Option("--top", help="Hypotheses and gains shown "
                                           "in text (all in JSON).")] = 15,
          rules: RulesOpt = None, vocab: VocabOpt = None,
          extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Rule relevance for one vehicle's view, each candidate's gain, and the chosen message."""
    from golsc_rules.comm.round import make_context
    from golsc_rules.comm.score import score_vehicle

    corpus = load_corpus_or_exit(rules, vocab, (), extend_rules, extend_vocab)
    rnd = load_round_or_exit(round_file, corpus)
    who = vehicle or rnd.vehicles[0]
    if who not in rnd.vehicles:
        typer.echo(f"error: {who!r} has no view in {round_file}", err=True)
        typer.echo(f"  help: the views are: {', '.join(rnd.vehicles)}", err=True)
        raise typer.Exit(EXIT_USAGE)
    rep = score_vehicle(make_context(corpus), rnd, who, budget,
                        _options(objective, prior, priors, family, granularity))
    if output_format is Fmt.json:
        typer.echo(json.dumps(score_json(rep), indent=2))
        return
    typer.echo(f"vehicle {rep.vehicle}: {len(rep.hypotheses)} hypotheses (rule x "
               f"{'duty' if rep.options.granularity == 'duty' else 'subject'}), "
               f"objective {rep.options.objective}, prior {rep.options.prior.name}, "
               f"family {rep.options.family}")
    typer.echo(f"{'rule':<10} {'subject':<8} {'prior':>7} {'post':>7} {'H prior':>8} "
               f"{'H post':>8}")
    for h in rep.hypotheses[:top]:
        who = h.subject if h.other is None else f"{h.subject},{h.other}"
        typer.echo(f"{h.rule_id:<10} {who:<8} {h.prior:7.4f} {h.posterior:7.4f} "
                   f"{h.prior * (1 - h.prior):8.4f} {h.posterior * (1 - h.posterior):8.4f}")
    typer.echo("gain per bit (first step), best first:")
    for atom, g in sorted(rep.gains, key=lambda x: (-x[1], x[0]))[:top]:
        typer.echo(f"  {g:+.6f}  {atom}")
    typer.echo(f"message ({len(rep.message)} atoms, {rep.bits} bits, gamma_s "
               f"{rep.gamma_s:+.6f}, uplink SR {_sr(rep.ul_sr)}):")
    for atom in rep.message:
        typer.echo(f"  {atom}")
    if rep.unscored:
        typer.echo(f"warning: the dials of {', '.join(rep.unscored)} did not converge; those "
                   "rules were scored 0", err=True)


def score_json(rep: Any) -> dict:
    return {"vehicle": rep.vehicle, "budget": rep.budget, "objective": rep.options.objective,
            "prior": rep.options.prior.name, "family": rep.options.family,
            "granularity": rep.options.granularity,
            "hypotheses": [{"rule": h.rule_id, "subject": h.subject, "other": h.other,
                            "weight": h.weight,
                            "prior": h.prior, "posterior": h.posterior,
                            "entropy_prior": h.prior * (1 - h.prior),
                            "entropy_posterior": h.posterior * (1 - h.posterior),
                            "log_c_evidence": {"mean_width": _finite(h.log_c_mean_width),
                                               "exact": _finite(h.log_c_exact)}}
                           for h in rep.hypotheses],
            "gains": [{"atom": a, "gain_per_bit": g} for a, g in rep.gains],
            "message": list(rep.message), "bits": rep.bits, "gamma_s": rep.gamma_s,
            "ul_sr": rep.ul_sr, "unscored": list(rep.unscored)}


def _finite(x: float | None) -> float | None:
    """JSON has no NaN: a value not computed (the mean-field fallback) is null."""
    return None if x is None or x != x else x


def round_(round_file: Annotated[Path, typer.Argument(help="A round file (JSON).")],
           strategy: Annotated[Strategy, typer.Option("--strategy", "-s",
                                                      help="Selection strategy.")]
           = Strategy.semantic,
           budget: BudgetOpt = 25,
           seed: Annotated[int, typer.Option("--seed", help="Seed of the random "
                                             "strategies.")] = 0,
           objective: ObjectiveOpt = Objective.shortfall,
           prior: PriorOpt = PriorName.symmetric, priors: PriorsOpt = None,
           family: FamilyOpt = Family.activation,
           granularity: GranularityOpt = Granularity.duty, output_format: FormatOpt = Fmt.text,
           rules: RulesOpt = None, vocab: VocabOpt = None,
           extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """One round: uplinks, fusion and closure at the roadside unit, downlinks, local closures."""
    from golsc_rules.comm.round import make_context, run_round

    corpus = load_corpus_or_exit(rules, vocab, (), extend_rules, extend_vocab)
    rnd = load_round_or_exit(round_file, corpus)
    rep = run_round(make_context(corpus), rnd, strategy.value, budget, seed,
                    _options(objective, prior, priors, family, granularity))
    if output_format is Fmt.json:
        typer.echo(json.dumps(round_json(rep), indent=2))
        return
    typer.echo(f"round {rep.path}: strategy {rep.strategy}, k = {rep.budget}, seed {rep.seed}; "
               f"full information derives {len(rep.full_duties)} duties, the roadside unit "
               f"{len(rep.rsu_duties)}")
    for d in rep.disagreements:
        typer.echo(f"sensor disagreement: {d}")
    for v in rep.vehicles:
        typer.echo(f"{v.name}: sent {plural(len(v.uplink), 'atom')}, received "
                   f"{len(v.downlink)} ({v.bits} bits); uplink SR {_sr(v.ul_sr)}, downlink SR "
                   f"{_sr(v.dl_sr)}; holds {plural(len(v.holds), 'duty')}, misses {len(v.missing)}")
        for duty, needs in v.needs:
            why = ", ".join(f"{n.atom} ({n.link} from {n.source})" for n in needs) or "-"
            typer.echo(f"  missing {duty}: needs {why}")


def round_json(rep: Any) -> dict:
    return {"round": rep.path, "strategy": rep.strategy, "budget": rep.budget,
            "seed": rep.seed, "objective": rep.options.objective,
            "prior": rep.options.prior.name, "family": rep.options.family,
            "granularity": rep.options.granularity,
            "full_duties": list(rep.full_duties), "rsu_duties": list(rep.rsu_duties),
            "disagreements": list(rep.disagreements),
            "vehicles": {v.name: {"holds": list(v.holds), "missing": list(v.missing),
                                  "uplink": list(v.uplink), "downlink": list(v.downlink),
                                  "ul_sr": v.ul_sr, "dl_sr": v.dl_sr, "bits": v.bits,
                                  "ul_bits": v.ul_bits, "dl_bits": v.dl_bits,
                                  "ul_relevant": v.ul_relevant, "dl_relevant": v.dl_relevant,
                                  "needs": {d: [{"atom": n.atom, "link": n.link,
                                                 "source": n.source} for n in needs]
                                            for d, needs in v.needs}}
                         for v in rep.vehicles}}


def calibrate(round_files: Annotated[list[Path], typer.Argument(help="Recorded round files.")],
              output: Annotated[Path, typer.Option("-o", "--output", help="The priors file "
                                                   "to write.")],
              rules: RulesOpt = None, vocab: VocabOpt = None,
              extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Per-predicate base rates from recorded rounds, for `--prior calibrated`."""
    from golsc_rules.closure.engine import compile_program
    from golsc_rules.comm.calibrate import base_rates, priors_json
    from golsc_rules.inductive.model import Prior

    corpus = load_corpus_or_exit(rules, vocab, (), extend_rules, extend_vocab)
    paths = sorted(round_files)
    rounds = [load_round_or_exit(p, corpus) for p in paths]
    try:
        program = compile_program(corpus)
    except GolscError as exc:  # unstratified rules: bad input
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None
    rates = base_rates(program, corpus.vocabulary, rounds)
    text = json.dumps(priors_json(rates, paths, Prior()), indent=2) + "\n"
    tmp = output.with_name(output.name + ".tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(output)
    except OSError as exc:
        typer.echo(f"error: cannot write {output}: {exc.strerror}", err=True)
        raise typer.Exit(EXIT_USAGE) from None
    typer.echo(f"wrote {output}: base rates of {len(rates)} predicates from "
               f"{len(rounds)} rounds")
