"""Benchmark: parse + lint (without --deep) of the whole bundled corpus.

Run: python bench/bench_lint.py [--repeat N]. Reports medians of N runs, in-process (warm: the
parsers already built) and as a fresh `golsc-rules lint` process (cold: imports, grammar cache
load, parse, lint, output). Target: under 1 s cold on the 2-core reference machine.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time

from golsc_rules.lint.runner import lint


def _warm(repeat: int) -> list[float]:
    lint()  # build the parsers once
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        result = lint()
        times.append(time.perf_counter() - t)
    assert result.corpus.rules
    return times


def _cold(repeat: int) -> list[float]:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "golsc_rules", "lint"], capture_output=True,
                       check=False)
        times.append(time.perf_counter() - t)
    return times


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    result = lint()
    warm, cold = _warm(args.repeat), _cold(args.repeat)
    report = {
        "rules": len(result.corpus.rules),
        "files": len(result.corpus.files),
        "warm_median_s": round(statistics.median(warm), 4),
        "warm_per_rule_ms": round(1000 * statistics.median(warm) / len(result.corpus.rules), 3),
        "cold_median_s": round(statistics.median(cold), 4),
        "target_s": 1.0,
        "repeat": args.repeat,
    }
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
