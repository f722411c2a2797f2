"""Benchmark: the closure Cn(scene + rules) per scene, our engine against clingo, in one run.

Run: python bench/bench_closure.py [--quick] [--repeat N]. For the bundled corpus and for a
generated 152-rule workload (`closure.generate`, chains 5 deep, and 3 deep in the full run), at
N = 5, 20, 100, 500, 2000 entities and dense variants, it times, interleaved in one process:

- ours, warm: `engine.closure(scene).atoms()` with the program compiled (and its join plans
  built) once beforehand;
- ours, cold: the same plus lowering and compiling the rules (`compile_program`) every time;
- clingo, warm: a fresh `clingo.Control`, then parse, ground and solve the exported program
  (`export.asp`, showing only the derived predicates) with the scene's facts, and read the model
  back in one piece (`model.symbols(shown=True)`); program and facts text made beforehand;
- clingo, cold: the same plus lowering the rules and writing the program and facts text;
- ours first and clingo first: the two cold runs with the lowering cache emptied before each
  (`ir.program.clear_cache()`), as for the first lowering in a new process. The cold runs come
  after them: both find the rules' lowerings cached (the same rule objects, lowered before),
  and ours the engine tables and plans kept on those clauses (`closure.plan`), as when a
  process compiles rules it has compiled before.

Each warm run follows an untimed run of the same contender, as when a process computes the
closures of many scenes in a row (a run right after the other contender's finds the CPU caches
full of the other's data: 2-3x slower on small scenes, for either). Before a row is measured, everything the process holds (corpus, scene, texts) is moved out
of the cyclic collector's reach (`gc.freeze()`), as a long-lived service would after loading:
otherwise the collector's full passes over that heap land at random in either contender's
runs. Medians of N runs; the ratio is ours/clingo (target: warm ratio at most 0.3). Every row checks
that both give the same set of derived atoms and the run exits 1 if any row differs. Prints a
markdown table. `--quick` runs small sizes with few repeats (seconds; tests/test_bench_smoke.py).
"""

from __future__ import annotations

import argparse
import gc
import os
import platform
import random
import statistics
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import clingo

from golsc_rules.closure import Engine, compile_program
from golsc_rules.closure.generate import (
    random_scene,
    workload_rules,
    workload_scene,
    workload_vocabulary,
)
from golsc_rules.export import asp
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.program import Lit, clear_cache, lower
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.scene import Scene
from golsc_rules.ir.vocabulary import Vocabulary

Atoms = frozenset[tuple[str, tuple[str, ...]]]
FULL_SIZES = ((5, False), (20, False), (100, False), (500, False), (2000, False),
              (500, True), (2000, True))
QUICK_SIZES = ((5, False), (20, False), (100, False), (100, True))
TARGET = 0.3


@dataclass(frozen=True)
class Workload:
    """A rule set, its vocabulary and a seeded scene maker."""

    name: str
    rules: tuple[Rule, ...]
    vocab: Vocabulary
    make_scene: Callable[[Engine, random.Random, int, bool], Scene]


@dataclass(frozen=True)
class Row:
    """One measured line of the table (times in seconds)."""

    workload: str
    n: int
    dense: bool
    facts: int
    derived: int
    ours_warm: float
    ours_cold: float
    clingo_warm: float
    clingo_cold: float
    same: bool
    ours_first: float = 0.0  # cold, with no rule lowered before in the process
    clingo_first: float = 0.0


def corpus_workload() -> Workload:
    corpus, _ = load_corpus()

    def scene(engine: Engine, rng: random.Random, n: int, dense: bool) -> Scene:
        return random_scene(corpus.vocabulary, engine.program, rng, n,
                            facts_per_entity=4.0 if dense else 2.0, plant=0.8 if dense else 0.6)

    return Workload(f"corpus ({len(corpus.rules)} rules)", corpus.rules, corpus.vocabulary,
                    scene)


def generated_workload(depth: int = 5) -> Workload:
    vocab = workload_vocabulary()

    def scene(engine: Engine, rng: random.Random, n: int, dense: bool) -> Scene:
        return workload_scene(vocab, rng, n, dense)

    return Workload(f"generated (152 rules, depth {depth})",
                    workload_rules(vocab, seed=0, depth=depth), vocab, scene)


# ---- the two contenders ----------------------------------------------------------------------
def ours(engine: Engine, scene: Scene) -> tuple[Lit, ...]:
    """The closure, read back in one piece: the sorted derived atoms."""
    return engine.closure(scene).atoms()


def our_atoms(lits: Sequence[Lit]) -> Atoms:
    return frozenset((a.pred, a.args) for a in lits)


def clingo_model(text: str) -> Sequence[clingo.Symbol]:
    """Parse, ground and solve; the shown atoms of the (unique) model, read in one piece."""
    ctl = clingo.Control(["--warn=none", "--models=1"])
    ctl.add("base", [], text)
    ctl.ground([("base", [])])
    with ctl.solve(yield_=True) as handle:
        for model in handle:
            return model.symbols(shown=True)
    raise RuntimeError("clingo found no model")


def clingo_text(w: Workload, scene: Scene) -> tuple[str, asp.AspNames]:
    """Lower the rules and write the ASP program with the scene's facts (clingo's 'compile')."""
    program = lower(list(w.rules), w.vocab)
    names = asp.names(program, list(w.vocab.predicates))
    return asp.program_text(program, names) + asp.facts_text(scene, names), names


def as_atoms(symbols: Sequence[clingo.Symbol], names: asp.AspNames) -> Atoms:
    def entity(s: clingo.Symbol) -> str:
        return s.string if s.type == clingo.SymbolType.String else s.name

    return frozenset((names.from_asp[s.name], tuple(entity(a) for a in s.arguments))
                     for s in symbols)


# ---- measuring -------------------------------------------------------------------------------
def _timed(fn: Callable[[], object]) -> tuple[float, object]:
    start = time.perf_counter()
    out = fn()
    return time.perf_counter() - start, out


def measure(w: Workload, engine: Engine, n: int, dense: bool, repeat: int) -> Row:
    scene = w.make_scene(engine, random.Random(f"{w.name}/{n}/{dense}"), n, dense)
    text, names = clingo_text(w, scene)
    gc.collect()
    gc.freeze()  # what the process holds is not the contenders' garbage (see the docstring)
    mine = ours(engine, scene)  # the plans it needs are made; compiled from the next run on
    theirs = as_atoms(clingo_model(text), names)
    same = our_atoms(mine) == theirs
    times: dict[str, list[float]] = {"ow": [], "oc": [], "cw": [], "cc": [], "of": [], "cf": []}
    for _ in range(repeat):  # interleaved, so that both see the same machine load
        clear_cache()  # as in a new process: no rule lowered yet
        t, first_model = _timed(lambda: clingo_model(clingo_text(w, scene)[0]))
        times["cf"].append(t)
        clear_cache()
        t, first = _timed(lambda: ours(compile_program(w.rules, w.vocab), scene))
        times["of"].append(t)  # ... and the cold runs below find what it made
        ours(engine, scene)  # each warm run follows one of its own (CPU caches, allocator)
        t, warm = _timed(lambda: ours(engine, scene))
        times["ow"].append(t)
        clingo_model(text)
        t, model = _timed(lambda: clingo_model(text))
        times["cw"].append(t)
        t, cold = _timed(lambda: ours(compile_program(w.rules, w.vocab), scene))
        times["oc"].append(t)
        t, cold_model = _timed(lambda: clingo_model(clingo_text(w, scene)[0]))
        times["cc"].append(t)
        same = same and warm == mine and cold == mine and first == mine \
            and as_atoms(model, names) == theirs and as_atoms(cold_model, names) == theirs \
            and as_atoms(first_model, names) == theirs  # type: ignore[arg-type]
    med = {k: statistics.median(v) for k, v in times.items()}
    return Row(w.name, n, dense, len(scene.facts), len(theirs), med["ow"], med["oc"], med["cw"],
               med["cc"], same, med["of"], med["cf"])


def run(sizes: Sequence[tuple[int, bool]], repeat: int, workloads: Sequence[Workload]
        ) -> list[Row]:
    rows = []
    for w in workloads:
        engine = compile_program(w.rules, w.vocab)
        rows += [measure(w, engine, n, dense, repeat) for n, dense in sizes]
    return rows


# ---- report ----------------------------------------------------------------------------------
def _ms(seconds: float) -> str:
    ms = 1000 * seconds
    return f"{ms:,.2f}" if ms < 100 else f"{ms:,.0f}"


def table(rows: Sequence[Row]) -> str:
    head = ("| workload | N | facts | derived | ours warm ms | ours cold ms | clingo ms "
            "| clingo cold ms | ours first ms | clingo first ms | ratio first | ratio warm "
            "| ratio cold | same atoms |")
    lines = [head, "|" + "---|" * 14]
    for r in rows:
        ratio_w, ratio_c = r.ours_warm / r.clingo_warm, r.ours_cold / r.clingo_cold
        ratio_f = f"{r.ours_first / r.clingo_first:.2f}" if r.clingo_first else "-"
        mark = "" if ratio_w <= TARGET else " (over 0.3)"
        lines.append(
            f"| {r.workload} | {r.n:,}{', dense' if r.dense else ''} | {r.facts:,} "
            f"| {r.derived:,} | {_ms(r.ours_warm)} | {_ms(r.ours_cold)} | {_ms(r.clingo_warm)} "
            f"| {_ms(r.clingo_cold)} | {_ms(r.ours_first)} | {_ms(r.clingo_first)} | {ratio_f} "
            f"| {ratio_w:.2f}{mark} | {ratio_c:.2f} | {'yes' if r.same else 'NO'} |")
    return "\n".join(lines)


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def header(repeat: int) -> str:
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return (f"Python {platform.python_version()}, clingo {clingo.__version__}, "
            f"{platform.system()} {platform.machine()}, {os.cpu_count()} cores ({_cpu()}); "
            f"medians of {repeat} runs; load average {load}")


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small sizes, few repeats")
    ap.add_argument("--repeat", type=int, default=None, help="runs per measurement")
    args = ap.parse_args(argv)
    repeat = args.repeat or (3 if args.quick else 7)
    sizes = QUICK_SIZES if args.quick else FULL_SIZES
    start = header(repeat)
    workloads = [corpus_workload(), generated_workload(5)]
    if not args.quick:
        workloads.append(generated_workload(3))
    rows = run(sizes, repeat, workloads)
    print(f"{start}\n\n{table(rows)}\n")
    print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if not all(r.same for r in rows):
        print("ours and clingo derived different atoms: the timings compare different answers",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
