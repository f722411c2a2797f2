"""Benchmark: a fresh `golsc-rules closure --facts SCENE`, as a new process, with a cold and a
warm corpus cache (golsc_rules/ir/cache.py), against clingo's command line on the exported
program (`golsc-rules export --to asp --facts SCENE`) for the same scene.

Run: python bench/bench_load.py [--repeat N] [--scene SCENE.json] [--quick]. Each run is a
new process, timed from start to exit, interleaved run by run:

- ours cold: `python -m golsc_rules closure --facts SCENE` with the cache folder emptied first
  (parses the rules with Lark and stores the entry);
- ours warm: the same with the entry in place (what a second command on an unchanged corpus
  costs);
- ours --no-cache: the same with the cache turned off (a parse, no write);
- clingo: `python -m clingo PROGRAM` (the pip package's command line; parse, ground, solve and
  print the model of the exported program with the scene's facts);
- floors: `python -c pass` (the interpreter's start) and `python -c "import
  golsc_rules.cli.main"` (our command's imports), to show where the warm time goes.

Medians (and minima) of N runs; the ratio is ours warm / clingo, the goal is at most 1. The
cache folder is a temporary one (GOLSC_RULES_CACHE_DIR), never the user's. The run checks that
ours and clingo give the same derived atoms, and exits 1 if they differ.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENE = REPO / "docs" / "examples" / "all-way-stop.json"
GOAL = 1.0  # [ratio] ours warm / clingo's command line


@dataclass(frozen=True)
class Row:
    """One contender's times in seconds."""

    name: str
    times: tuple[float, ...]

    @property
    def median(self) -> float:
        return statistics.median(self.times)


def run(argv: list[str], env: dict[str, str]) -> tuple[float, str]:
    """(wall seconds, stdout) of one fresh process; it must succeed."""
    start = time.perf_counter()
    done = subprocess.run(argv, cwd=REPO, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    if done.returncode not in (0, 10, 30):  # clingo exits 10/30 on SATISFIABLE
        sys.exit(f"{' '.join(argv)} failed ({done.returncode}):\n{done.stderr}")
    return seconds, done.stdout


def our_atoms(text: str) -> set[str]:
    """`MustYield(v1, p1)` lines of `closure`'s text output, as clingo prints them."""
    out = set()
    for line in text.splitlines():
        m = re.fullmatch(r"([A-Z]\w*)\((.*)\)", line)
        if m:
            name = re.sub(r"(?<!^)(?=[A-Z])", "_", m.group(1)).lower()
            out.add(f"{name}({m.group(2).replace(' ', '')})")
    return out


def clingo_atoms(text: str) -> set[str]:
    """The atoms of the model clingo prints after `Answer: 1`."""
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("Answer:"))
    return set(lines[at + 1].split())


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--scene", type=Path, default=SCENE)
    parser.add_argument("--quick", action="store_true", help="3 runs each")
    args = parser.parse_args()
    repeat = 3 if args.quick else args.repeat
    py = sys.executable
    folder = Path(tempfile.mkdtemp(prefix="golsc-bench-load-"))
    cache = folder / "cache"
    env = dict(os.environ, GOLSC_RULES_CACHE_DIR=str(cache))
    env.pop("GOLSC_RULES_NO_CACHE", None)
    try:
        _, program = run([py, "-m", "golsc_rules", "export", "--to", "asp", "--facts",
                          str(args.scene)], env)
        lp = folder / "program.lp"
        lp.write_text(program, encoding="utf-8")
        closure = [py, "-m", "golsc_rules", "closure", "--facts", str(args.scene)]
        contenders: dict[str, tuple[list[str], Callable[[], None]]] = {
            "ours, cold cache": (closure, lambda: shutil.rmtree(cache, ignore_errors=True)),
            "ours, warm cache": (closure, lambda: None),
            "ours, --no-cache": ([py, "-m", "golsc_rules", "--no-cache", *closure[3:]],
                                 lambda: None),
            "clingo CLI": ([py, "-m", "clingo", "--warn=none", str(lp)], lambda: None),
            "floor: python -c pass": ([py, "-c", "pass"], lambda: None),
            "floor: import golsc_rules.cli.main": ([py, "-c", "import golsc_rules.cli.main"],
                                                   lambda: None),
        }
        times: dict[str, list[float]] = {name: [] for name in contenders}
        _, ours = run(closure, env)  # fills the cache; the warm runs find it
        _, theirs = run(contenders["clingo CLI"][0], env)
        same = our_atoms(ours) == clingo_atoms(theirs)
        for _ in range(repeat):
            for name, (argv, before) in contenders.items():
                before()
                seconds, _ = run(argv, env)
                times[name].append(seconds)
            run(closure, env)  # leave the cache warm for the next warm run
    finally:
        shutil.rmtree(folder, ignore_errors=True)
    rows = [Row(name, tuple(t)) for name, t in times.items()]
    print(table(rows, args.scene, repeat, len(our_atoms(ours)), same))
    return 0 if same else 1


def table(rows: list[Row], scene: Path, repeat: int, atoms: int, same: bool) -> str:
    """The markdown table, the ratio line and the check line."""
    clingo = next(r for r in rows if r.name == "clingo CLI").median
    warm = next(r for r in rows if r.name == "ours, warm cache").median
    lines = [f"fresh process per run, {repeat} runs each, scene {scene.name} "
             f"({atoms} derived atoms), Python {sys.version.split()[0]}", "",
             "| contender | median [s] | min [s] | / clingo |", "|---|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r.name} | {r.median:.3f} | {min(r.times):.3f} | "
                     f"{r.median / clingo:.2f} |")
    verdict = "met" if warm / clingo <= GOAL else f"not met (goal at most {GOAL:.1f})"
    lines += ["", f"ours warm / clingo CLI: {warm / clingo:.2f}: {verdict}",
              f"same derived atoms as clingo: {'yes' if same else 'NO'}"]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
