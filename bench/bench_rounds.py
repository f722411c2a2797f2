"""The selection table over the recorded rounds (docs/inductive.md), and encoder timings.

    python bench/bench_rounds.py [--budget 25] [--generated N [--first-seed S]] [--out FILE]

For each strategy and option, over corpus/rounds/*.json: mean uplink SR and downlink SR over
the vehicles that had relevant atoms, duties missed by any vehicle (all, and stop/yield ones),
bits, and the median wall time of one round. Every number printed here is measured by this run.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from golsc_rules.comm.calibrate import load_priors
from golsc_rules.comm.encoder import Options
from golsc_rules.comm.round import make_context, run_round
from golsc_rules.inductive.model import Prior, sceptical_prior
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.comm.generate import random_round
from golsc_rules.ir.rounds import load_round, parse_round
from golsc_rules.syntax.source import decode_source

ROOT = Path(__file__).resolve().parent.parent
SCEPTICAL = sceptical_prior()


def configs(calibrated: Prior) -> list[tuple[str, str, Options]]:
    """Every strategy and option measured; `Options()` is the default (per-duty hypotheses)."""
    subject = "subject"
    return [("full", "full", Options()), ("none", "none", Options()),
            ("uniform", "uniform", Options()), ("premise", "premise", Options()),
            ("semantic shortfall symmetric", "semantic", Options("shortfall")),
            ("semantic shortfall symmetric, per subject", "semantic",
             Options("shortfall", granularity=subject)),
            ("semantic shortfall calibrated", "semantic", Options("shortfall",
                                                                  prior=calibrated)),
            ("semantic shortfall calibrated, per subject", "semantic",
             Options("shortfall", prior=calibrated, granularity=subject)),
            ("semantic shortfall sceptical", "semantic", Options("shortfall", prior=SCEPTICAL)),
            ("semantic shortfall sceptical, per subject", "semantic",
             Options("shortfall", prior=SCEPTICAL, granularity=subject)),
            ("semantic shortfall symmetric, no bundles", "semantic",
             Options("shortfall", bundles=False)),
            ("semantic distortion symmetric", "semantic", Options("distortion")),
            ("semantic distortion calibrated", "semantic", Options("distortion",
                                                                   prior=calibrated)),
            ("semantic gamma-s symmetric", "semantic", Options("gamma-s")),
            ("semantic shortfall symmetric, generalization", "semantic",
             Options("shortfall", family="generalization"))]


def _pct(xs: list[float]) -> str:
    return f"{100 * statistics.mean(xs):.1f}%" if xs else "-"


def _generated(ctx, seed: int):  # type: ignore[no-untyped-def]
    """A seeded random round over the corpus (3 vehicles, 8 entities, 60 facts, bodies planted)."""
    data = random_round(ctx.vocab, seed, 3, 8, 60, ctx.engine.program)
    rnd, diags = parse_round(decode_source(json.dumps(data).encode(), f"generated-{seed}.json"),
                             ctx.vocab)
    assert rnd is not None, diags
    return rnd


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=int, default=25)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--generated", type=int, default=0, metavar="N",
                    help="measure on N seeded generated rounds (held out: not the bundled ones)")
    ap.add_argument("--first-seed", type=int, default=0, metavar="S",
                    help="the generated rounds' seeds start here (S, S + 1, ..., S + N - 1)")
    ap.add_argument("--only", action="append", default=[], metavar="TEXT",
                    help="only the strategies whose label contains TEXT (repeatable)")
    args = ap.parse_args()
    corpus, _ = load_corpus()
    ctx = make_context(corpus)
    if args.generated:
        rounds = [_generated(ctx, seed)
                  for seed in range(args.first_seed, args.first_seed + args.generated)]
    else:
        rounds = [load_round(p, corpus.vocabulary)[0]
                  for p in sorted((ROOT / "corpus" / "rounds").glob("*.json"))]
    calibrated = load_priors(ROOT / "corpus" / "vocab" / "priors.json")
    lines = ["| strategy | uplink SR | downlink SR | duties missed | stop/yield missed | "
             "bits | median s/round |", "|---|---|---|---|---|---|---|"]
    for label, strategy, opts in configs(calibrated):
        if args.only and not any(t in label for t in args.only):
            continue
        ul, dl, missed, critical, bits, times = [], [], 0, 0, 0, []
        for rnd in rounds:
            t = time.perf_counter()
            rep = run_round(ctx, rnd, strategy, args.budget, 0, opts)
            times.append(time.perf_counter() - t)
            for v in rep.vehicles:
                if v.ul_sr is not None:
                    ul.append(v.ul_sr)
                if v.dl_sr is not None:
                    dl.append(v.dl_sr)
                missed += len(v.missing)
                critical += sum(1 for m in v.missing if m.startswith(("MustStop", "MustYield")))
                bits += v.bits
        lines.append(f"| {label} | {_pct(ul)} | {_pct(dl)} | {missed} | {critical} | {bits} | "
                     f"{statistics.median(times):.2f} |")
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    if args.out:
        args.out.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
