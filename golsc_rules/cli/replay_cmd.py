"""`golsc-rules replay`: closed-loop highway-env replays of the scenarios (issue 8), one JSON
record per run and the run's recorded rounds, in the corpus/rounds format."""

from __future__ import annotations

import dataclasses
import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, Optional

import typer

from golsc_rules.cli.common import plural, usage_error
from golsc_rules.comm import STRATEGIES

if TYPE_CHECKING:
    from golsc_rules.sim.world import Scenario

BUDGET_FREE = ("full", "none")  # strategies whose messages do not depend on k: run once per seed


class Fmt(str, Enum):
    text = "text"
    json = "json"


class Executor(str, Enum):
    local = "local"
    dask = "dask"


@dataclass(frozen=True)
class Job:
    """One run: a scenario under a strategy, a budget k and a seed."""

    scenario: str
    strategy: str
    budget: int
    seed: int

    @property
    def stem(self) -> str:
        """The file name of its record, and the folder of its rounds."""
        return f"{self.scenario}__{self.strategy}__k{self.budget}__s{self.seed}"


class UsageError(Exception):
    """A mistake on the command line: one line of message and one of help."""

    def __init__(self, message: str, help_: str) -> None:
        super().__init__(message)
        self.help = help_


def register(app: typer.Typer) -> None:
    """Add the `replay` command."""
    app.command("replay")(replay)


def split(values: Sequence[str]) -> list[str]:
    """Comma-separated values, repeated options allowed: `a,b` `c` -> [a, b, c] (in order)."""
    out: list[str] = []
    for v in values:
        out.extend(s.strip() for s in v.split(",") if s.strip())
    return list(dict.fromkeys(out))


def scenarios_named(names: Sequence[str]) -> list[str]:
    """The scenario module names asked for (`all`, or none given: every one), checked."""
    from golsc_rules.sim.scenarios import SCENARIOS

    wanted = split(names) or ["all"]
    if "all" in wanted:
        return list(SCENARIOS)
    bad = [n for n in wanted if n not in SCENARIOS]
    if bad:
        raise UsageError(f"unknown scenario {', '.join(map(repr, bad))}",
                         f"the scenarios are: {', '.join(SCENARIOS)} (or all)")
    return wanted


def strategies_named(values: Sequence[str]) -> list[str]:
    """The strategies asked for, checked."""
    wanted = split(values)
    bad = [s for s in wanted if s not in STRATEGIES]
    if bad or not wanted:
        raise UsageError(f"unknown strategy {', '.join(map(repr, bad)) or '(none given)'}",
                         f"the strategies are: {', '.join(STRATEGIES)}")
    return wanted


def budgets_given(values: Sequence[str]) -> list[int]:
    """The budgets k asked for: non-negative integers."""
    out = []
    for v in split(values):
        if not v.isdigit():
            raise UsageError(f"--budget takes non-negative integers, got {v!r}",
                             "give one or more budgets, e.g. --budget 5,10,25")
        out.append(int(v))
    if not out:
        raise UsageError("--budget is empty", "give one or more budgets, e.g. --budget 25")
    return list(dict.fromkeys(out))


def plan(scenarios: Sequence[str], strategies: Sequence[str], budgets: Sequence[int],
         seeds: int) -> list[Job]:
    """Every run, scenario by scenario, then strategy, budget and seed."""
    return [Job(n, s, k, seed) for n in scenarios for s in strategies for k in budgets
            for seed in range(seeds)]


def record_text(record: dict) -> str:
    """A record as its file holds it: the same run gives the same bytes."""
    return json.dumps(record, indent=2, ensure_ascii=False) + "\n"


@dataclass(frozen=True)
class Sweep:
    """How the runs are carried out: where, how many at a time, and the animations' target."""

    jobs: int = 1
    executor: str = "local"
    address: str | None = None
    gif: Path | None = None


def replay_command(scenarios: Sequence[str], strategies: Sequence[str], budgets: Sequence[int],
                   seeds: int, out: Path | None = None, duration: float | None = None,
                   on_run: Callable[[Job], None] | None = None, sweep: Sweep = Sweep()
                   ) -> list[dict]:
    """Run every job, write each record (and its rounds) under `out` and its animation under
    `sweep.gif`, return the records in job order. `duration` [s] cuts each scenario short;
    the runs go to `sweep.jobs` processes of `sweep.executor` (sim.parallel); `on_run` is
    called for each job as its run finishes. Records are written in job order, the same
    bytes for any number of jobs."""
    from golsc_rules.sim.parallel import RunSpec, run_all

    todo = plan(scenarios, strategies, budgets, seeds)
    runs: dict[tuple[str, str, int, int], int] = {}  # a run's key -> its index in specs
    specs: list[RunSpec] = []
    served: list[int] = []  # per job, the index of the run that gives its record
    for job in todo:
        key = (job.scenario, job.strategy, -1 if job.strategy in BUDGET_FREE else job.budget,
               job.seed)  # full and none: one run per seed, its messages do not depend on k
        if key not in runs:
            runs[key] = len(specs)
            specs.append(RunSpec(job.scenario, job.strategy, job.budget, job.seed, duration,
                                 keep_rounds=out is not None, gif=sweep.gif is not None))
        served.append(runs[key])
    users: dict[int, list[Job]] = {}
    for job, i in zip(todo, served):
        users.setdefault(i, []).append(job)

    def done(i: int, _output: object) -> None:
        for job in users[i]:
            if on_run is not None:
                on_run(job)

    outputs = run_all(specs, sweep.jobs, sweep.executor, sweep.address, on_done=done)
    records = []
    for job, i in zip(todo, served):
        output = outputs[i]
        record = dataclasses.replace(output.result, budget=job.budget).record()
        if out is not None:
            write_run(out, job, record, output.rounds)
        if sweep.gif is not None and output.gif is not None:
            write_gif(gif_path(sweep.gif, job, len(todo)), output.gif)
        records.append(record)
    return records


def gif_path(gif: Path, job: Job, runs: int) -> Path:
    """Where a run's animation goes: `gif` itself when it names a .gif file (one run), else
    `gif/STEM.gif`."""
    if gif.suffix.lower() == ".gif" and runs == 1:
        return gif
    return gif / f"{job.stem}.gif"


def write_gif(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)


def write_run(out: Path, job: Job, record: dict, rounds: Sequence[str]) -> None:
    """out/records/STEM.json, and out/rounds/STEM/round-NNN.json (one per 0.5 s round)."""
    rec_dir, round_dir = out / "records", out / "rounds" / job.stem
    rec_dir.mkdir(parents=True, exist_ok=True)
    round_dir.mkdir(parents=True, exist_ok=True)
    for old in round_dir.glob("round-*.json"):  # a shorter rerun leaves no stale rounds
        old.unlink()
    (rec_dir / f"{job.stem}.json").write_text(record_text(record), encoding="utf-8")
    for i, data in enumerate(rounds):
        (round_dir / f"round-{i:03d}.json").write_text(data + "\n", encoding="utf-8")


def summary_lines(records: Sequence[dict]) -> list[str]:
    """One line per run, then per scenario, strategy and k: runs with a collision."""
    lines = [f"{'scenario':<20} {'strategy':<9} {'k':>3} {'seed':>4} {'collisions':>10} "
             f"{'min gap':>8} {'mean DS':>7} {'mean UL SR':>10} {'mean DL SR':>10}"]
    groups: dict[tuple[str, str, int], list[dict]] = {}
    for r in records:
        vs = list(r["vehicles"].values())
        ds = sum(v["ds"] for v in vs) / max(len(vs), 1)
        lines.append(f"{r['scenario']:<20} {r['strategy']:<9} {r['budget']:>3} {r['seed']:>4} "
                     f"{len(r['collisions']):>10} {_num(r['min_gap']):>8} {ds:>7.3f} "
                     f"{_sr([v['ul_sr'] for v in vs]):>10} {_sr([v['dl_sr'] for v in vs]):>10}")
        groups.setdefault((r["scenario"], r["strategy"], r["budget"]), []).append(r)
    for (name, strategy, k), rs in groups.items():
        hit = sum(bool(r["collisions"]) for r in rs)
        lines.append(f"{name} / {strategy} / k = {k}: {hit} of {plural(len(rs), 'run')} "
                     "with a collision")
    return lines


def _num(x: float | None) -> str:
    return "-" if x is None else f"{x:.2f}"


def _sr(values: Sequence[float | None]) -> str:
    vals = [v for v in values if v is not None]
    return "-" if not vals else f"{100 * sum(vals) / len(vals):.1f}%"


def replay(scenario: Annotated[Optional[list[str]], typer.Argument(
               help="Scenario module names (comma-separated or repeated), or all (default).",
               show_default=False)] = None,
           strategy: Annotated[list[str], typer.Option(
               "--strategy", "-s", help="Strategies, comma-separated: semantic, uniform, "
               "premise, full, none.")] = ["full"],
           budget: Annotated[list[str], typer.Option(
               "--budget", "-k", help="Budgets k (atoms per message), comma-separated.")]
           = ["25"],
           seeds: Annotated[int, typer.Option("--seeds", min=1, help="Seeds 0 .. N-1 per "
                                              "scenario, strategy and budget.")] = 1,
           out: Annotated[Optional[Path], typer.Option(
               "--out", help="Write each run's record to DIR/records/ and its rounds to "
               "DIR/rounds/.", show_default=False)] = None,
           duration: Annotated[Optional[float], typer.Option(
               "--duration", min=0.5, help="Cut every scenario after this many seconds "
               "(default: each scenario's own).", show_default=False)] = None,
           jobs: Annotated[int, typer.Option("--jobs", "-j", min=1, help="Runs at a time, "
                                             "each in a process of its own.")] = 1,
           executor: Annotated[Executor, typer.Option(
               "--executor", help="local: a process pool here; dask: Dask distributed (a "
               "LocalCluster of --jobs workers, or the scheduler at --address).")]
           = Executor.local,
           address: Annotated[Optional[str], typer.Option(
               "--address", help="With --executor dask: the scheduler, e.g. "
               "tcp://10.0.0.5:8786.", show_default=False)] = None,
           gif: Annotated[Optional[Path], typer.Option(
               "--gif", help="An animation of each run: FILE.gif for a single run, else a "
               "folder of STEM.gif (the --out folder itself: into DIR/animations/, where "
               "report looks).", show_default=False)] = None,
           output_format: Annotated[Fmt, typer.Option("--format", help="Output format.")]
           = Fmt.text) -> None:
    """Run scenarios in highway-env: each vehicle perceives, shares through the roadside unit
    and drives by the duties it holds; one JSON record per run."""
    import importlib.util

    if importlib.util.find_spec("highway_env") is None:  # the sim extra; only sim imports it
        usage_error("the replays need highway-env, which is not installed",
              "install the sim extra: pip install '.[sim]'")
    try:
        names = scenarios_named(scenario or [])
        strategies, budgets = strategies_named(strategy), budgets_given(budget)
    except UsageError as exc:
        usage_error(str(exc), exc.help)
    if out is not None and out.exists() and not out.is_dir():
        usage_error(f"--out {out} is a file", "give a folder (it is created if missing)")
    try:
        gif = gif_target(gif, out, len(plan(names, strategies, budgets, seeds)))
        check_executor(executor.value, address)
    except UsageError as exc:
        usage_error(str(exc), exc.help)
    sweep = Sweep(jobs, executor.value, address, gif)
    try:
        records = _run_with_progress(names, strategies, budgets, seeds, out, duration, sweep)
    except OSError as exc:  # a Dask scheduler that does not answer
        if sweep.executor != "dask":
            raise
        usage_error(f"cannot reach the Dask scheduler at {address}: {exc}",
                    "start one (dask scheduler) or leave out --address for a local cluster")
    if output_format is Fmt.json:
        typer.echo(json.dumps(records, indent=2, ensure_ascii=False))
        return
    for line in summary_lines(records):
        typer.echo(line)
    if out is not None:
        typer.echo(f"wrote {plural(len(records), 'record')} to "
                   f"{out / 'records'} and their rounds to {out / 'rounds'}")
    if gif is not None:
        where = gif if gif.suffix.lower() == ".gif" and len(records) == 1 else gif / "STEM.gif"
        typer.echo(f"wrote {plural(len(records), 'animation')} to {where}")


def gif_target(gif: Path | None, out: Path | None, runs: int) -> Path | None:
    """The --gif target, checked: a .gif file takes one run; the --out folder itself means
    its animations/ subfolder (where `report` looks for them)."""
    if gif is None:
        return None
    if gif.suffix.lower() == ".gif":
        if runs != 1:
            raise UsageError(f"--gif {gif} names one file but there are {runs} runs",
                             "give a folder instead: each run's animation is FOLDER/STEM.gif")
        return gif
    if gif.exists() and not gif.is_dir():
        raise UsageError(f"--gif {gif} is a file", "give a folder, or a FILE.gif for one run")
    if out is not None and gif.resolve() == out.resolve():
        return out / "animations"
    return gif


def check_executor(executor: str, address: str | None) -> None:
    """--address goes with --executor dask, which needs Dask distributed installed."""
    import importlib.util

    if address is not None and executor != "dask":
        raise UsageError("--address is only for --executor dask",
                         "add --executor dask, or leave out --address")
    if executor == "dask" and importlib.util.find_spec("distributed") is None:
        raise UsageError("--executor dask needs Dask distributed, which is not installed",
                         "install the sim extra: pip install '.[sim]'")


def _run_with_progress(names: Sequence[str], strategies: Sequence[str], budgets: Sequence[int],
                       seeds: int, out: Path | None, duration: float | None,
                       sweep: Sweep = Sweep()) -> list[dict]:
    """The runs, with a progress bar on standard error when it is a terminal (it counts the
    runs as they finish, in whatever order)."""
    if not sys.stderr.isatty():
        return replay_command(names, strategies, budgets, seeds, out, duration, sweep=sweep)
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, \
        TimeRemainingColumn

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TimeRemainingColumn())
    with Progress(*columns, console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("replay", total=len(plan(names, strategies, budgets, seeds)))

        def step(job: Job) -> None:
            bar.update(task, advance=1, description=job.stem)

        return replay_command(names, strategies, budgets, seeds, out, duration, on_run=step,
                              sweep=sweep)
