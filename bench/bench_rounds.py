"""The selection table over the recorded rounds (docs/inductive.md), and encoder timings.

    python bench/bench_rounds.py [--budget 25] [--out docs/rounds-table.md]

For each strategy and option, over corpus/rounds/*.json: mean uplink SR and downlink SR over
the vehicles that had relevant atoms, duties missed by any vehicle (all, and stop/yield ones),
bits, and the median wall time of one round. Every number printed here is measured by this run.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from golsc_rules.comm.calibrate import load_priors
from golsc_rules.comm.encoder import Options
from golsc_rules.comm.round import make_context, run_round
from golsc_rules.inductive.model import Prior
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.rounds import load_round

ROOT = Path(__file__).resolve().parent.parent


def configs(calibrated: Prior) -> list[tuple[str, str, Options]]:
    return [("full", "full", Options()), ("none", "none", Options()),
            ("uniform", "uniform", Options()), ("premise", "premise", Options()),
            ("semantic shortfall symmetric", "semantic", Options("shortfall")),
            ("semantic shortfall calibrated", "semantic", Options("shortfall",
                                                                  prior=calibrated)),
            ("semantic shortfall symmetric, no bundles", "semantic",
             Options("shortfall", bundles=False)),
            ("semantic distortion symmetric", "semantic", Options("distortion")),
            ("semantic distortion calibrated", "semantic", Options("distortion",
                                                                   prior=calibrated)),
            ("semantic gamma-s symmetric", "semantic", Options("gamma-s")),
            ("semantic shortfall symmetric, generalization", "semantic",
             Options("shortfall", family="generalization"))]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=int, default=25)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    corpus, _ = load_corpus()
    ctx = make_context(corpus)
    rounds = [load_round(p, corpus.vocabulary)[0] for p in sorted((ROOT / "corpus" / "rounds")
                                                                 .glob("*.json"))]
    calibrated = load_priors(ROOT / "corpus" / "vocab" / "priors.json")
    lines = [f"| strategy | uplink SR | downlink SR | duties missed | stop/yield missed | "
             f"bits | median s/round |", "|---|---|---|---|---|---|---|"]
    for label, strategy, opts in configs(calibrated):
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
        lines.append(f"| {label} | {100 * statistics.mean(ul):.1f}% | "
                     f"{100 * statistics.mean(dl):.1f}% | {missed} | {critical} | {bits} | "
                     f"{statistics.median(times):.2f} |")
        print(lines[-1], flush=True)
    text = "\n".join(lines) + "\n"
    if args.out:
        args.out.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
