"""Speed of the semantic encoder and of the round, against the cheapest baselines in one run.

    python bench/bench_encoder.py [--quick] [--skip-uplink] [--vehicles V...] [--out FILE]

Measured, each as a median over seeds (fresh model-count caches, so every number is a cold
selection):
- uplink selection of k = 25 atoms from about N candidates (N = 50, 100, 200) against the whole
  corpus, semantic (shortfall) and the `premise` baseline, and their ratio; each semantic
  uplink again on the caches the first left (warm: a replay's case, whose caches live across
  its rounds);
- downlink selection for one vehicle;
- a whole round with V vehicles;
- uplink selection on a 20-entity scene against generated rule sets of 10, 50 and 152 rules;
- the grouped rule model against the full-enumeration oracle (corpus rules with T <= 12).
The targets of the issue (5 ms uplink, 2 ms downlink, 250 ms for a 100-vehicle round) are
printed beside the measurements.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import random
import statistics
import time
from pathlib import Path

import numpy as np

from golsc_rules.closure.engine import compile_program
from golsc_rules.closure.generate import workload_rules, workload_scene, workload_vocabulary
from golsc_rules.comm.encoder import Options
from golsc_rules.comm.generate import random_round
from golsc_rules.comm.message import as_lit, code_for, sort_key
from golsc_rules.comm.round import (
    Context,
    context_for,
    make_context,
    run_round,
    select_downlink,
    select_uplink,
)
from golsc_rules.inductive.model import Evidence, Prior, WmcCache, score_rule
from golsc_rules.inductive.oracle import enumerated_activation
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.rounds import Round, load_round, parse_round
from golsc_rules.syntax.source import decode_source

K = 25  # [atoms] the budget
DOWN_K = 2  # [atoms] a downlink budget below the candidates, so that there is a choice
ROUNDS = Path(__file__).resolve().parent.parent / "corpus" / "rounds"
OPTIONS = Options("shortfall")


def _fresh(ctx: Context) -> Context:
    return dataclasses.replace(ctx, cache=WmcCache())


def _median(xs: list[float]) -> float:
    return statistics.median(xs)


def _round(ctx: Context, seed: int, vehicles: int, entities: int, facts: int) -> Round:
    data = random_round(ctx.vocab, seed, vehicles, entities, facts, ctx.engine.program)
    rnd, diags = parse_round(decode_source(json.dumps(data).encode(), f"gen-{seed}.json"),
                             ctx.vocab)
    assert rnd is not None, diags
    return rnd


def uplink_rows(ctx: Context, sizes: list[int], seeds: int) -> list[str]:
    rows = []
    for n in sizes:
        sem, pre, got, warm = [], [], [], []
        for seed in range(seeds):
            rnd = _round(ctx, seed, 1, max(6, n // 10), (3 * n) // 5)  # sort facts make the rest
            know = sorted({as_lit(f) for f in rnd.view(rnd.vehicles[0])}, key=sort_key)
            got.append(len(know))
            code = code_for(ctx.vocab, len(rnd.entities))
            c = _fresh(ctx)
            t = time.perf_counter()
            select_uplink(c, know, "semantic", K, "b", code, OPTIONS)
            sem.append(time.perf_counter() - t)
            t = time.perf_counter()
            select_uplink(c, know, "semantic", K, "b", code, OPTIONS)
            warm.append(time.perf_counter() - t)
            t = time.perf_counter()
            select_uplink(c, know, "premise", K, "b", code, OPTIONS)
            pre.append(time.perf_counter() - t)
        rows.append(f"| uplink, {int(_median(got))} candidates | {1000 * _median(sem):.0f} ms "
                    f"(warm caches: {1000 * _median(warm):.0f} ms) | "
                    f"{1000 * _median(pre):.3f} ms | {_median(sem) / _median(pre):.0f}x | 5 ms |")
        print(rows[-1], flush=True)
    return rows


def downlink_row(ctx: Context, rounds: list[Round]) -> str:
    """Downlink for each vehicle of the bundled rounds, from the full-information closure."""
    times, sizes = [], []
    for rnd in rounds:
        facts = [as_lit(f) for _, fs in rnd.sources() for f in fs]
        rsu = ctx.engine.closure(facts)
        code = code_for(ctx.vocab, len(rnd.entities))
        for v in rnd.vehicles:
            up = [as_lit(f) for f in rnd.view(v)][:K]
            sizes.append(sum(1 for a in rsu.atoms() if v in a.args))
            c = _fresh(ctx)
            t = time.perf_counter()
            select_downlink(c, rsu, v, up, "semantic", DOWN_K, "b", code, OPTIONS)
            times.append(time.perf_counter() - t)
    row = (f"| downlink, one vehicle, k = {DOWN_K} of {int(_median(sizes))} candidate duties | "
           f"{1000 * _median(times):.1f} ms | | | 2 ms |")
    print(row, flush=True)
    return row


def round_rows(ctx: Context, vehicles: list[int], seeds: int) -> list[str]:
    rows = []
    for n in vehicles:
        times = []
        for seed in range(seeds):
            rnd = _round(ctx, seed, n, max(8, 2 * n), 15 * n)
            c = _fresh(ctx)
            t = time.perf_counter()
            run_round(c, rnd, "semantic", K, seed, OPTIONS)
            times.append(time.perf_counter() - t)
        target = "250 ms (100 vehicles)" if n == 100 else ""
        rows.append(f"| round, {n} vehicles | {_median(times):.2f} s | | | {target} |")
        print(rows[-1], flush=True)
    return rows


def rules_rows(counts: list[int], seeds: int) -> list[str]:
    vocab = workload_vocabulary()
    rows = []
    for n in counts:
        ctx = context_for(compile_program(workload_rules(vocab, 0, n, 3), vocab), vocab)
        times = []
        for seed in range(seeds):
            scene = workload_scene(vocab, random.Random(seed), 20)
            know = sorted({as_lit(f) for f in scene.facts}, key=sort_key)
            code = code_for(vocab, 20)
            t = time.perf_counter()
            select_uplink(_fresh(ctx), know, "semantic", K, "b", code, OPTIONS)
            times.append(time.perf_counter() - t)
        rows.append(f"| uplink, a 20-entity scene ({len(know)} candidates), {n} generated rules | "
                    f"{1000 * _median(times):.0f} ms | | | |")
        print(rows[-1], flush=True)
    return rows


def oracle_rows(ctx: Context) -> list[str]:
    rows = []
    rng = np.random.default_rng(0)
    ents = ("a", "b", "c", "d")
    for m in [m for m in ctx.models if 8 <= m.language.T <= 12][:6]:
        values = {(p, args[:len(pos)]): bool(rng.random() < 0.6)
                  for p, pos in m.language.slots
                  for args in [tuple(rng.choice(ents, 2, replace=False))]}
        ev = Evidence(ents, values)
        t = time.perf_counter()
        score_rule(m, ev, Prior(), ents, WmcCache())
        grouped = time.perf_counter() - t
        t = time.perf_counter()
        for e in ents:
            enumerated_activation(m, ev, Prior(), e)
        oracle = time.perf_counter() - t
        rows.append(f"| {m.rule_id} (T = {m.language.T}) | {1000 * grouped:.2f} ms | "
                    f"{1000 * oracle:.1f} ms | {oracle / grouped:.0f}x |")
        print(rows[-1], flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="small sizes only")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--skip-uplink", action="store_true", help="leave out the uplink curve")
    ap.add_argument("--vehicles", type=int, nargs="*", default=None, metavar="V",
                    help="rounds of V vehicles to time (default 2 5; the target is for 100)")

    args = ap.parse_args()
    corpus, _ = load_corpus()
    ctx = make_context(corpus)
    seeds = 2
    sizes = [50, 100] if args.quick else [50, 100, 200]
    out = ["| measurement | semantic (shortfall) | premise baseline | ratio | target |",
           "|---|---|---|---|---|"]
    if not args.skip_uplink:
        out += uplink_rows(ctx, sizes, seeds)
    bundled = [load_round(p, ctx.vocab)[0] for p in sorted(ROUNDS.glob("*.json"))]
    out.append(downlink_row(ctx, [r for r in bundled if r is not None]))
    vehicles = args.vehicles if args.vehicles is not None else [2] if args.quick else [2, 5]
    out += round_rows(ctx, vehicles, 1 if any(v >= 50 for v in vehicles) else seeds)
    out += rules_rows([10, 50] if args.quick else [10, 50, 152], seeds)
    out += ["", "| rule | grouped model | enumeration oracle | ratio |", "|---|---|---|---|"]
    out += oracle_rows(ctx)
    if args.out:
        args.out.write_text("\n".join(out) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
