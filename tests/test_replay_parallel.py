"""Sweeps of replays in parallel and their animations (issue 8, `replay --jobs/--executor/--gif`):
a local process pool and a Dask cluster give the serial run's records byte for byte, and a run's
GIF is deterministic and lands where `report` shows it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip("highway_env")

import numpy as np  # noqa: E402
import typer  # noqa: E402
from PIL import Image, ImageSequence  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from golsc_rules.cli.replay_cmd import Job, Sweep, record_text, register, replay_command  # noqa: E402
from golsc_rules.report import html_page, load_runs, table  # noqa: E402
from golsc_rules.sim.parallel import RunSpec, execute  # noqa: E402
from golsc_rules.sim.render import GIF_FRAME_MS, GIF_SIZE  # noqa: E402

CHEAP = "stopped_hidden"  # the cheapest scenario: 2 controlled vehicles, 3 road users
SHORT = 2.0  # [s] of simulated time: 4 rounds, enough to compare records


def _cli() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """golsc-rules (the replay command alone)."""

    register(app)
    return app


def _texts(records: list[dict]) -> list[str]:
    return [record_text(r) for r in records]


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*"))
            if p.is_file()}


def test_a_dask_cluster_gives_the_serial_records_and_counts_finished_runs() -> None:
    distributed = pytest.importorskip("distributed")  # here: importing it costs about 0.5 s
    finished: list[Job] = []
    serial = replay_command([CHEAP], ["none", "full"], [5, 25], 1, duration=SHORT)
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        sweep = Sweep(executor="dask", address=cluster.scheduler_address)
        on_dask = replay_command([CHEAP], ["none", "full"], [5, 25], 1, duration=SHORT,
                                 on_run=finished.append, sweep=sweep)
    assert _texts(on_dask) == _texts(serial)
    assert [(r["strategy"], r["budget"]) for r in on_dask] == [
        ("none", 5), ("none", 25), ("full", 5), ("full", 25)]
    # two runs (full and none do not depend on k), four records: the bar counts all four
    assert sorted(j.stem for j in finished) == sorted(
        f"{CHEAP}__{s}__k{k}__s0" for s in ("none", "full") for k in (5, 25))


def test_a_gif_is_deterministic_and_written_where_the_report_shows_it(tmp_path: Path) -> None:
    res = CliRunner().invoke(_cli(), ["replay", CHEAP, "--strategy", "none", "--duration",
                                      str(SHORT), "--out", str(tmp_path), "--gif",
                                      str(tmp_path)])
    assert res.exit_code == 0, res.output
    stem = f"{CHEAP}__none__k25__s0"
    gif = tmp_path / "animations" / f"{stem}.gif"
    image = Image.open(gif)
    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(image)]
    record = json.loads((tmp_path / "records" / f"{stem}.json").read_text())
    assert len(frames) == record["rounds"] + 1  # one per round, and the end
    assert frames[0].shape == (GIF_SIZE, GIF_SIZE, 3) and image.info["duration"] == GIF_FRAME_MS
    assert len(np.unique(frames[-1].reshape(-1, 3), axis=0)) > 2  # not a blank frame
    assert not np.array_equal(frames[0], frames[-1])  # the vehicles moved
    again = execute(RunSpec(CHEAP, "none", 25, 0, SHORT, gif=True))
    assert again.gif == gif.read_bytes()
    assert record_text(again.result.record()) == record_text(record)  # drawing changes nothing
    runs = load_runs(tmp_path)
    page = html_page(table(runs), runs, tmp_path, tmp_path)
    assert f'<img src="animations/{stem}.gif"' in page


@pytest.mark.parametrize(("args", "message"), [
    (["--strategy", "none,full", "--gif", "one.gif"], "names one file but there are 2 runs"),
    (["--address", "tcp://127.0.0.1:1"], "--address is only for --executor dask"),
    (["--jobs", "0"], "--jobs"),
])
def test_sweep_usage_errors(args: list[str], message: str) -> None:
    res = CliRunner().invoke(_cli(), ["replay", CHEAP, *args])
    assert res.exit_code == 2 and message in res.output, res.output
    assert "Traceback" not in res.output


@pytest.mark.slow
def test_a_process_pool_and_a_dask_cluster_write_the_serial_files(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    args = ([CHEAP, "left_turn_truck"], ["none", "full"], [25], 2)
    serial = replay_command(*args, out=tmp_path / "one", duration=SHORT)
    pooled = replay_command(*args, out=tmp_path / "pool", duration=SHORT, sweep=Sweep(jobs=2))
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask = replay_command(*args, out=tmp_path / "dask", duration=SHORT,
                                 sweep=Sweep(executor="dask", address=cluster.scheduler_address))
    assert _texts(pooled) == _texts(serial) == _texts(on_dask)
    one = _files(tmp_path / "one")
    assert len(one) > 8 and _files(tmp_path / "pool") == one == _files(tmp_path / "dask")


@pytest.mark.slow
def test_a_local_dask_cluster_from_the_command_line() -> None:
    pytest.importorskip("distributed")
    res = CliRunner().invoke(_cli(), ["replay", CHEAP, "--strategy", "none,full", "--duration",
                                      str(SHORT), "--executor", "dask", "--jobs", "2",
                                      "--format", "json"])
    assert res.exit_code == 0, res.output
    serial = replay_command([CHEAP], ["none", "full"], [25], 1, duration=SHORT)
    assert json.loads(res.output) == serial
