"""Sweeps of replays in parallel: a run is a picklable `RunSpec`, `execute` runs one (in any
process: each builds its own corpus context once, `replay.default_context`), and `run_all` maps
the specs inline, on a local process pool or on a Dask cluster, giving the outputs in spec order.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any

from golsc_rules.sim.replay import RunResult, replay

EXECUTORS = ("local", "dask")
CONNECT_TIMEOUT = 10  # [s] to reach a Dask scheduler before giving up
#: the process start method: no fork, so no worker inherits a half-built Z3 or pygame state
START_METHOD = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


@dataclass(frozen=True)
class RunSpec:
    """One simulation: a scenario (module name) under a strategy, budget k and seed."""

    scenario: str
    strategy: str
    budget: int
    seed: int
    duration: float | None = None  # [s] cut the scenario short (None: its own duration)
    keep_rounds: bool = False
    gif: bool = False


@dataclass(frozen=True)
class RunOutput:
    """What a run sends back: its result, its rounds as JSON and its animation (GIF bytes)."""

    result: RunResult
    rounds: tuple[str, ...]
    gif: bytes | None


def execute(spec: RunSpec) -> RunOutput:
    """Run one spec in this process (the same spec gives the same output, in any process)."""
    from golsc_rules.sim.scenarios import SCENARIOS

    scenario = SCENARIOS[spec.scenario]
    if spec.duration is not None:
        scenario = dataclasses.replace(scenario, duration=spec.duration)
    film = None
    if spec.gif:
        from golsc_rules.sim.render import Film

        film = Film()
    result, kept = replay(scenario, spec.strategy, spec.budget, spec.seed,
                          keep_rounds=spec.keep_rounds, frames=film)
    return RunOutput(result, tuple(o.data for o in kept), film.gif() if film else None)


Done = Callable[[int, RunOutput], None]  # called with a spec's index when its run has finished


def run_all(specs: Sequence[RunSpec], jobs: int = 1, executor: str = "local",
            address: str | None = None, on_done: Done | None = None) -> list[RunOutput]:
    """Every spec's output, in spec order, whatever the order they finish in."""
    if executor not in EXECUTORS:
        raise ValueError(f"unknown executor {executor!r}; the executors are "
                         f"{', '.join(EXECUTORS)}")
    if executor == "dask":
        finished = _on_dask(specs, address, jobs)
    elif jobs <= 1 or len(specs) <= 1:
        finished = ((i, execute(s)) for i, s in enumerate(specs))
    else:
        finished = _on_pool(specs, jobs)
    out: dict[int, RunOutput] = {}
    for i, output in finished:
        out[i] = output
        if on_done is not None:
            on_done(i, output)
    return [out[i] for i in range(len(specs))]


def _on_pool(specs: Sequence[RunSpec], jobs: int) -> Iterator[tuple[int, RunOutput]]:
    context = multiprocessing.get_context(START_METHOD)
    with ProcessPoolExecutor(max_workers=min(jobs, len(specs)), mp_context=context) as pool:
        futures: dict[Future[RunOutput], int] = {pool.submit(execute, s): i
                                                 for i, s in enumerate(specs)}
        for future in as_completed(futures):
            yield futures[future], future.result()


def _on_dask(specs: Sequence[RunSpec], address: str | None, jobs: int
             ) -> Iterator[tuple[int, RunOutput]]:
    """On the Dask scheduler at `address`, or (None) on a LocalCluster of `jobs` processes."""
    from distributed import Client, LocalCluster, as_completed as dask_completed

    cluster: Any = None
    if address is None:
        cluster = LocalCluster(n_workers=max(jobs, 1), threads_per_worker=1,
                               dashboard_address=None)
        address = cluster.scheduler_address
    try:
        with Client(address, timeout=CONNECT_TIMEOUT) as client:
            futures = client.map(execute, list(specs), pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            for future in dask_completed(futures):
                yield index[future.key], future.result()
    finally:
        if cluster is not None:
            cluster.close()
