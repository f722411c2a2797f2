"""`golsc-rules report DIR` (golsc_rules/report.py, cli/report_cmd.py): the results table, the
plots and the HTML page of hand-written run records; bad records exit 2, located."""

from __future__ import annotations

import csv
import json
import os
import struct
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest
import typer
from typer.testing import CliRunner

from golsc_rules import report as R
from golsc_rules.cli import report_cmd

CHROMIUM = Path("/usr/bin/chromium")
# a 1x1 GIF, standing in for a run's animation
GIF = (b"GIF89a\x01\x00\x01\x00\x80\x00\x00\x00\x00\x00\xff\xff\xff!\xf9\x04\x01\x00\x00\x00"
       b"\x00,\x00\x00\x00\x00\x01\x00\x01\x00\x00\x02\x02D\x01\x00;")


def _vehicle(ds: float, ul: float | None, dl: float | None) -> dict:
    return {"rc": ds, "ip": 1.0, "ds": ds, "ul_sr": ul, "dl_sr": dl, "bits": 100}


FAILURE = {"vehicle": "v1", "partner": "v2", "time": 8.0, "round_time": 6.5,
           "missing": ["MustYield(v1, v2)"],
           "needs": {"MustYield(v1, v2)": ["OnRightOf(v2, v1) (uplink from v3)"]}}
RECORDS = {
    # one crash of two connected vehicles: in the record once for each, counted once
    "alpha__uniform__k5__s0": {
        "scenario": "alpha", "strategy": "uniform", "budget": 5, "seed": 0,
        "collisions": [{"vehicle": "v1", "partner": "v2", "partner_type": "vehicle", "time": 8.0},
                       {"vehicle": "v2", "partner": "v1", "partner_type": "vehicle", "time": 8.0}],
        "vehicles": {"v1": _vehicle(0.5, 0.4, 1.0), "v2": _vehicle(0.7, 0.6, None)},
        "min_gap": 0.0, "rounds": 20, "sim_time": 10.0, "failures": [FAILURE]},
    "alpha__uniform__k5__s1": {
        "scenario": "alpha", "strategy": "uniform", "budget": 5, "seed": 1, "collisions": [],
        "vehicles": {"v1": _vehicle(0.9, 0.8, 1.0), "v2": _vehicle(1.0, 1.0, 0.5)},
        "min_gap": 3.5, "rounds": 20, "sim_time": 10.0, "failures": []},
    "alpha__uniform__k25__s0": {
        "scenario": "alpha", "strategy": "uniform", "budget": 25, "seed": 0, "collisions": [],
        "vehicles": {"v1": _vehicle(1.0, 1.0, 1.0), "v2": _vehicle(1.0, 1.0, 1.0)},
        "min_gap": 4.0, "rounds": 20, "sim_time": 10.0, "failures": []},
    # an older record: no failures, no min_gap; a pedestrian hit, analysis missing
    "beta__none__k25__s0": {
        "scenario": "beta", "strategy": "none", "budget": 25, "seed": 0,
        "collisions": [{"vehicle": "v1", "partner": "p1", "partner_type": "pedestrian",
                        "time": 5.5}],
        "vehicles": {"v1": _vehicle(0.25, 0.0, None)}},
}


def _write(folder: Path, records: dict[str, dict]) -> Path:
    (folder / "records").mkdir(parents=True, exist_ok=True)
    for stem, rec in records.items():
        (folder / "records" / f"{stem}.json").write_text(json.dumps(rec, indent=2) + "\n")
    return folder


def _cli() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """golsc-rules (the report command alone)."""

    report_cmd.register(app)
    return app


def _report(*args: str) -> tuple[int, str]:
    res = CliRunner().invoke(_cli(), ["report", *args])
    return res.exit_code, res.output


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """runs/ with the records and one animation, and the report written into runs/."""
    runs = _write(tmp_path_factory.mktemp("report") / "runs", RECORDS)
    (runs / "animations").mkdir()
    (runs / "animations" / "alpha__uniform__k5__s0.gif").write_bytes(GIF)
    code, out = _report(str(runs))
    assert code == 0, out
    return runs


def test_table_numbers(tmp_path: Path) -> None:
    runs = R.load_runs(_write(tmp_path, RECORDS))
    assert [r.stem for r in runs] == ["alpha__uniform__k5__s0", "alpha__uniform__k5__s1",
                                      "alpha__uniform__k25__s0", "beta__none__k25__s0"]
    assert [r.collisions for r in runs] == [1, 0, 0, 1]
    rows = R.table(runs)
    assert [(r.scenario, r.strategy, r.k, r.seeds) for r in rows] == [
        ("alpha", "uniform", 5, (0, 1)), ("alpha", "uniform", 25, (0,)), ("beta", "none", 25, (0,))]
    a5 = rows[0]
    # per run: DS 0.6 and 0.95, UL SR 0.5 and 0.9, DL SR 1.0 (v2 has none) and 0.75
    assert a5.ds.mean == pytest.approx(0.775) and a5.ds.std == pytest.approx(0.35 / 2 ** 0.5)
    assert a5.ul_sr.mean == pytest.approx(0.7) and a5.ul_sr.std == pytest.approx(0.4 / 2 ** 0.5)
    assert a5.dl_sr.mean == pytest.approx(0.875) and a5.dl_sr.std == pytest.approx(0.25 / 2 ** 0.5)
    assert (a5.collisions.mean, a5.total_collisions, a5.runs_with_collision) == (0.5, 1, 1)
    assert rows[1].ds == R.Stat(1.0, None, 1)  # one seed: no spread
    assert rows[2].dl_sr == R.Stat(None, None, 0)
    assert R.cells(a5) == ("alpha", "uniform", "5", "2", "70.0 ± 28.3", "87.5 ± 17.7",
                           "0.775 ± 0.247", "0.50 ± 0.71", "1 (1)")
    assert R.cells(rows[2]) == ("beta", "none", "25", "1", "0.0", "-", "0.250", "1.00", "1 (1)")


def test_markdown_and_csv(made: Path) -> None:
    md = (made / "results.md").read_text()
    assert "| alpha | uniform | 5 | 2 | 70.0 ± 28.3 | 87.5 ± 17.7 | 0.775 ± 0.247 | 0.50 ± 0.71 " \
           "| 1 (1) |" in md
    assert "sample standard deviation" in md
    with (made / "results.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["scenario"], r["strategy"], r["k"]) for r in rows] == [
        ("alpha", "uniform", "5"), ("alpha", "uniform", "25"), ("beta", "none", "25")]
    assert float(rows[0]["ds_mean"]) == pytest.approx(0.775)
    assert float(rows[0]["ul_sr_std"]) == pytest.approx(0.282843, abs=1e-6)
    assert rows[1]["ds_std"] == "" and rows[2]["dl_sr_mean"] == ""
    assert rows[2]["collisions_total"] == "1" and rows[0]["runs_with_collision"] == "1"


def _png_size(data: bytes) -> tuple[int, int]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_plots_are_pngs_of_the_expected_size(made: Path) -> None:
    # two scenarios: two panels of 4 x 3 in at 100 dpi
    assert R.plot_size(R.table(R.load_runs(made))) == (800, 300)
    for p in R.PLOTS:
        data = (made / p.file).read_bytes()
        assert _png_size(data) == (800, 300), p.file
        assert b"Software" not in data and b"atplotlib" not in data  # no version in the bytes


class _Refs(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.refs: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.refs += [v for k, v in attrs if k in ("src", "href") and v]


def test_html_page_references_exist(made: Path) -> None:
    page = (made / "index.html").read_text()
    parser = _Refs()
    parser.feed(page)
    assert parser.refs and not [r for r in parser.refs if ":" in r or r.startswith("/")]
    assert not [r for r in parser.refs if not (made / r).is_file()]
    assert {p.file for p in R.PLOTS} | {"results.md", "results.csv",
                                        "animations/alpha__uniform__k5__s0.gif",
                                        "records/beta__none__k25__s0.json"} <= set(parser.refs)
    assert page.count("no animation: `golsc-rules replay ... --out ROOT --gif ROOT` writes one") == 3
    assert '<table id="results">' in page and "<td>70.0 ± 28.3</td>" in page
    # the failure analysis: the missing duty and the dropped atom; none in the old record
    assert "<code>MustYield(v1, v2)</code> needed the dropped atoms: <code>OnRightOf(v2, v1) " \
           "(uplink from v3)</code>" in page
    assert "the record has no failure analysis" in page


def test_same_records_give_the_same_bytes(made: Path, tmp_path: Path) -> None:
    runs = R.load_runs(made)
    rows = R.table(runs)
    assert R.markdown(rows).encode() == (made / "results.md").read_bytes()
    assert R.csv_text(rows).encode() == (made / "results.csv").read_bytes()
    assert R.html_page(rows, runs, made, made).encode() == (made / "index.html").read_bytes()
    assert R.plot_png(rows, R.PLOTS[1]) == (made / R.PLOTS[1].file).read_bytes()
    # written elsewhere (--out), the page's links still lead to the records and the animation
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "index.html").write_text(R.html_page(rows, runs, made, tmp_path / "a"))
    parser = _Refs()
    parser.feed((tmp_path / "a" / "index.html").read_text())
    local = [r for r in parser.refs if r.startswith("..")]
    assert len(local) == len(runs) + 1 and all((tmp_path / "a" / r).is_file() for r in local)
    assert any(r.endswith("animations/alpha__uniform__k5__s0.gif") for r in local)


def test_a_file_as_out_exits_2(made: Path, tmp_path: Path) -> None:
    (tmp_path / "f").write_text("")
    code, out = _report(str(made), "--out", str(tmp_path / "f"))
    assert code == 2 and "--out" in out and "is a file" in out and "help:" in out


def _bad(tmp_path: Path, text: str) -> tuple[int, str]:
    (tmp_path / "records").mkdir(exist_ok=True)
    (tmp_path / "records" / "bad.json").write_text(text)
    return _report(str(tmp_path))


def test_a_folder_without_records_exits_2(tmp_path: Path) -> None:
    code, out = _report(str(tmp_path))
    assert code == 2 and "E110" in out and "no run records" in out and "help:" in out
    code, out = _report(str(tmp_path / "missing"))
    assert code == 2 and "does not exist" in out
    assert not (tmp_path / "results.md").exists()


def test_malformed_json_is_located(tmp_path: Path) -> None:
    code, out = _bad(tmp_path, '{\n  "scenario": "alpha",\n  "seed": 0,\n}\n')
    assert code == 2 and "bad.json:4:1: E130 error: malformed JSON" in out, out
    assert "Traceback" not in out


def test_wrong_field_is_located_at_its_key(tmp_path: Path) -> None:
    rec = json.loads(json.dumps(RECORDS["alpha__uniform__k25__s0"]))
    rec["vehicles"]["v2"]["ds"] = 1.4
    text = json.dumps(rec, indent=2)
    line = text[:text.index('"ds": 1.4')].count("\n") + 1
    code, out = _bad(tmp_path, text)
    assert code == 2 and f"bad.json:{line}:7: E170 error: 'ds' of vehicle 'v2' must be a " \
                         "number in [0, 1], not 1.4" in out, out
    del rec["seed"]
    code, out = _bad(tmp_path, json.dumps(rec))
    assert code == 2 and "bad.json:1:1: E170 error: the record has no 'seed'" in out, out


def test_a_run_recorded_twice_is_an_error(tmp_path: Path) -> None:
    _write(tmp_path, {"a": RECORDS["beta__none__k25__s0"], "b": RECORDS["beta__none__k25__s0"]})
    code, out = _report(str(tmp_path))
    assert code == 2 and "E170" in out and "is also recorded in" in out, out


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs Debian's chromium in /usr/bin")
def test_the_page_renders_in_headless_chromium(made: Path, tmp_path: Path) -> None:
    res = subprocess.run(
        [str(CHROMIUM), "--headless", "--no-sandbox", "--disable-gpu",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--no-first-run", f"--user-data-dir={tmp_path}", "--dump-dom",
         (made / "index.html").as_uri()],
        capture_output=True, text=True, timeout=60, env={**os.environ, "HOME": str(tmp_path)})
    assert res.returncode == 0, res.stderr[-2000:]
    dom = res.stdout
    assert '<table id="results">' in dom and "<td>87.5 ± 17.7</td>" in dom
    assert dom.count("<tr>") == 4 and 'src="ds.png"' in dom


@pytest.mark.slow
def test_report_reads_what_replay_writes(tmp_path: Path) -> None:
    pytest.importorskip("highway_env")
    from golsc_rules.cli.replay_cmd import replay_command

    replay_command(["stopped_hidden"], ["none", "full"], [5, 25], 2, tmp_path, duration=11.0)
    code, out = _report(str(tmp_path), "--out", str(tmp_path / "report"))
    assert code == 0 and "wrote results.md, results.csv, index.html, ds.png" in out, out
    rows = list(csv.DictReader((tmp_path / "report" / "results.csv").open(newline="")))
    assert [(r["strategy"], r["k"], r["seeds"]) for r in rows] == [
        ("full", "5", "2"), ("full", "25", "2"), ("none", "5", "2"), ("none", "25", "2")]
    assert [r["runs_with_collision"] for r in rows] == ["0", "0", "2", "2"]
    page = (tmp_path / "report" / "index.html").read_text()
    assert page.count("failure analysis:") == 4 and "needed the dropped atoms" in page
    assert 'href="../records/stopped_hidden__full__k5__s0.json"' in page
    assert _png_size((tmp_path / "report" / "ds.png").read_bytes()) == (400, 300)
