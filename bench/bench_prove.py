"""Benchmark: `golsc-rules prove` on the bundled corpus, per check and for `--check all`.

Run: python bench/bench_prove.py [--repeat N] [--bound K]. Each run is a fresh
`golsc-rules prove --check C --format json` process (the solver notes: heavy batches run faster
in a fresh process), so "wall" includes start-up, loading the corpus and building the encodings;
"check" is the check's own time as the report gives it. Medians of N runs, and the machine's
load average when the runs started (the machine is shared). Target: `all` under 10 s.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

CHECKS = ("consistency", "conflicts", "redundancy", "vacuity", "equivalence", "all")


def run(check: str, bound: int) -> tuple[float, dict[str, object]]:
    start = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "golsc_rules", "prove", "--check", check,
                           "--bound", str(bound), "--format", "json"],
                          capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    return wall, json.loads(proc.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--bound", type=int, default=4)
    args = ap.parse_args()
    load = os.getloadavg()[0]
    print(f"bundled corpus, --bound {args.bound}, medians of {args.repeat} fresh processes, "
          f"load average {load:.2f} on {os.cpu_count()} cores")
    print("| check | status | asked | wall [s] | check [s] |")
    print("|---|---|---|---|---|")
    for check in CHECKS:
        walls, inner, report = [], [], {}
        for _ in range(args.repeat):
            wall, report = run(check, args.bound)
            walls.append(wall)
            results = report["checks"]  # type: ignore[index]
            inner.append(sum(r["seconds"] for r in results))  # type: ignore[union-attr]
        results = report["checks"]  # type: ignore[index]
        status = "passed" if report["passed"] else "failed"
        asked = sum(r["asked"] for r in results)  # type: ignore[union-attr]
        print(f"| {check} | {status} | {asked} | {statistics.median(walls):.2f} | "
              f"{statistics.median(inner):.2f} |")


if __name__ == "__main__":
    main()
