"""Smoke test of bench/bench_closure.py --quick: it runs, and ours and clingo derive the same
atoms on every row (no timing is asserted: the machine is shared)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import REPO

pytest.importorskip("clingo")


def test_quick_closure_bench_agrees_with_clingo_on_every_row():
    out = subprocess.run([sys.executable, str(REPO / "bench" / "bench_closure.py"), "--quick"],
                         capture_output=True, text=True, timeout=300, check=False)
    assert out.returncode == 0, out.stdout + out.stderr
    rows = [line for line in out.stdout.splitlines()
            if line.startswith(("| corpus", "| generated"))]
    assert len(rows) == 8, out.stdout
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert cells[-1] == "yes", row
        assert int(cells[3].replace(",", "")) > 0, row  # something was derived
        assert all(float(c.split()[0].replace(",", "")) > 0 for c in cells[4:10]), row


def test_a_row_that_disagrees_is_marked_and_a_slow_one_flagged():
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_closure",
                                                  REPO / "bench" / "bench_closure.py")
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    sys.modules["bench_closure"] = bench
    spec.loader.exec_module(bench)
    rows = [bench.Row("w", 5, False, 10, 3, 0.001, 0.01, 0.01, 0.02, True),
            bench.Row("w", 20, True, 10, 3, 0.005, 0.01, 0.01, 0.02, False)]
    lines = bench.table(rows).splitlines()
    assert lines[2].endswith("| 0.10 | 0.50 | yes |")
    assert "| 20, dense |" in lines[3] and lines[3].endswith("| 0.50 (over 0.3) | 0.50 | NO |")
