"""Benchmark: `golsc-rules prove` on the bundled corpus, per check and for `--check all`, and
the verdict cache: `--check all` cold, warm, and after adding one rule.

Run: python bench/bench_prove.py [--repeat N] [--bound K] [--only-cache]. Each run is a fresh
`golsc-rules prove --check C --format json` process (the solver notes: heavy batches run faster
in a fresh process), so "wall" includes start-up, loading the corpus and building the encodings;
"check" is the check's own time as the report gives it. Medians of N runs, and the machine's
load average when the runs started (the machine is shared). Target: `all` under 10 s.

The cache table runs with a fresh GOLSC_RULES_CACHE_DIR: "cold" is the first run (the verdict
cache and the corpus cache empty), "warm" the same command again, "one rule added" the bundled
corpus extended (`--extend-rules`) with one new rule file in a temporary folder, a rule whose
duty conflicts with corpus rules, run after a warm run of the bundled corpus. Target: under 2 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CHECKS = ("consistency", "conflicts", "redundancy", "vacuity", "equivalence", "all")
# A new rule over the bundled vocabulary whose duty excludes corpus rules' (it proceeds
# where others must yield).
NEW_RULE = '''rule TS-900 "Proceed when the paths cross"
  handbook "Traffic signals > Solid green"
  fol forall x, y. PathsCross(x, y) -> must Proceed(x)
'''


def run(check: str, bound: int, extra: tuple[str, ...] = (), env: dict[str, str] | None = None
        ) -> tuple[float, dict[str, object]]:
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "golsc_rules", "prove", "--check", check,
                           "--bound", str(bound), "--format", "json", *extra],
                          capture_output=True, text=True, check=False, env=env)
    wall = time.perf_counter() - start
    return wall, json.loads(proc.stdout)


def per_check(args: argparse.Namespace) -> None:
    env = {**os.environ, "GOLSC_RULES_NO_CACHE": "1"}  # the solver's time, not the cache's
    print("| check | status | asked | wall [s] | check [s] |")
    print("|---|---|---|---|---|")
    for check in CHECKS:
        walls, inner, report = [], [], {}
        for _ in range(args.repeat):
            wall, report = run(check, args.bound, env=env)
            walls.append(wall)
            results = report["checks"]  # type: ignore[index]
            inner.append(sum(r["seconds"] for r in results))  # type: ignore[union-attr]
        results = report["checks"]  # type: ignore[index]
        status = "passed" if report["passed"] else "failed"
        asked = sum(r["asked"] for r in results)  # type: ignore[union-attr]
        print(f"| {check} | {status} | {asked} | {statistics.median(walls):.2f} | "
              f"{statistics.median(inner):.2f} |")


def cached(args: argparse.Namespace) -> None:
    rows: dict[str, list[float]] = {"cold": [], "warm": [], "one rule added": []}
    for _ in range(args.repeat):
        with tempfile.TemporaryDirectory(prefix="bench-prove-") as tmp:
            env = {**os.environ, "GOLSC_RULES_CACHE_DIR": str(Path(tmp) / "cache")}
            env.pop("GOLSC_RULES_NO_CACHE", None)
            new = Path(tmp) / "new.rules"
            new.write_text(NEW_RULE, encoding="utf-8")
            rows["cold"].append(run("all", args.bound, env=env)[0])
            rows["warm"].append(run("all", args.bound, env=env)[0])
            rows["one rule added"].append(
                run("all", args.bound, ("--extend-rules", str(new)), env)[0])
    cold = statistics.median(rows["cold"])
    print("| `prove --check all` | wall [s] | cold / this |")
    print("|---|---|---|")
    for name, walls in rows.items():
        wall = statistics.median(walls)
        print(f"| {name} | {wall:.2f} | {cold / wall:.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bound", type=int, default=4)
    ap.add_argument("--only-cache", action="store_true", help="only the verdict cache table")
    args = ap.parse_args()
    load = os.getloadavg()[0]
    print(f"bundled corpus, --bound {args.bound}, medians of {args.repeat} fresh processes, "
          f"load average {load:.2f} on {os.cpu_count()} cores")
    if not args.only_cache:
        per_check(args)
    cached(args)


if __name__ == "__main__":
    main()
