"""What our layers add per simulation step against highway-env's own step, and the replay loop's
speed as a multiple of real time (docs/replay.md).

    python bench/bench_replay.py [--strategy full] [--budget 25] [--seeds 3] [SCENARIO ...]

Per scenario (default: every one), over the given seeds: the wall time per 0.5 s policy step of
each stage of sim.replay's loop (perceive + describe + parse + build the round; run_round;
drive; highway-env's env.step, which runs 10 frames at 20 Hz), the share our layers take, and
simulated seconds per wall second. Every number printed is measured by this run.
"""

from __future__ import annotations

import argparse
import statistics
import time

from golsc_rules.comm.round import run_round
from golsc_rules.sim.policy import RulePolicy
from golsc_rules.sim.replay import default_context, drive, observe
from golsc_rules.sim.scenarios import SCENARIOS
from golsc_rules.sim.world import ROUND_S, Scenario, make_env

STAGES = ("observe", "round", "drive", "env.step")


def time_run(scenario: Scenario, strategy: str, budget: int, seed: int) -> dict[str, list[float]]:
    """[s] wall time of each stage, per policy step, over one run."""
    corpus, ctx = default_context()
    env = make_env(scenario, seed)
    out: dict[str, list[float]] = {s: [] for s in STAGES}
    for i in range(int(round(scenario.duration / ROUND_S))):
        t0 = time.perf_counter()
        obs = observe(env, scenario, corpus)
        t1 = time.perf_counter()
        report = run_round(ctx, obs.round, strategy, budget, seed * 1000 + i)
        t2 = time.perf_counter()
        drive(env, scenario, report, RulePolicy(), obs.descriptions)
        t3 = time.perf_counter()
        env.step(None)
        t4 = time.perf_counter()
        for stage, dt in zip(STAGES, (t1 - t0, t2 - t1, t3 - t2, t4 - t3)):
            out[stage].append(dt)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("scenarios", nargs="*", default=list(SCENARIOS))
    ap.add_argument("--strategy", default="full")
    ap.add_argument("--budget", type=int, default=25)
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    default_context()  # the corpus and its compiled context, once, outside the timings
    print(f"strategy {args.strategy}, k = {args.budget}, seeds 0-{args.seeds - 1}; "
          "medians per 0.5 s policy step [ms]")
    print(f"{'scenario':<20} {'vehicles':>8} " + " ".join(f"{s:>9}" for s in STAGES)
          + f" {'ours/env':>8} {'x real time':>11}")
    for name in args.scenarios:
        scenario = SCENARIOS[name]
        runs = []
        wall = 0.0
        for seed in range(args.seeds):
            t = time.perf_counter()
            runs.append(time_run(scenario, args.strategy, args.budget, seed))
            wall += time.perf_counter() - t
        med = {s: 1000 * statistics.median(x for r in runs for x in r[s]) for s in STAGES}
        ours = med["observe"] + med["round"] + med["drive"]
        steps = sum(len(r["env.step"]) for r in runs)
        controlled = sum(a.controlled for a in scenario.actors)
        print(f"{name:<20} {controlled:>8} " + " ".join(f"{med[s]:9.1f}" for s in STAGES)
              + f" {ours / med['env.step']:8.1f} {steps * ROUND_S / wall:11.1f}")


if __name__ == "__main__":
    main()
