"""The replay report (issue 8): reads the run records `golsc-rules replay --out DIR` wrote and
renders the results table (Markdown, CSV), plots against k (PNG) and one static HTML page.

Records are plain JSON (`RunResult.record()` in sim/replay.py), so this layer needs no simulator.
Spread is the sample standard deviation over seeds (n - 1); none for a single seed.
"""

from __future__ import annotations

import csv
import html
import io
import json
import math
import os
import statistics
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import quote

from golsc_rules.comm import STRATEGIES
from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.ir.scene import Keys, first_char, key_at, object_keys, read_source_file
from golsc_rules.syntax.source import Source

CODE = "E170"
ANIMATION_DIR = "animations"  # ROOT/animations/STEM.gif: a run's animation, when one exists
PANEL_W, PANEL_H, DPI = 4.0, 3.0, 100  # [in] [in] [px/in] one plot panel per scenario
PANELS_PER_ROW = 3
SHAPE = ('{"scenario": "...", "strategy": "...", "budget": 25, "seed": 0, "collisions": [...], '
         '"vehicles": {"v1": {"rc": 1.0, "ip": 1.0, "ds": 1.0, "ul_sr": 1.0, "dl_sr": 1.0, '
         '"bits": 0}}}')


# ---- the records -------------------------------------------------------------------------------
@dataclass(frozen=True)
class Crash:
    """One collision entry of a record."""

    vehicle: str
    partner: str
    partner_type: str
    time: float  # [s]


@dataclass(frozen=True)
class Failure:
    """A collision's failure analysis as the record states it (sim/replay.py `Failure`)."""

    vehicle: str
    partner: str
    time: float  # [s] of the collision
    round_time: float | None  # [s] the round the missing duties are from
    missing: tuple[str, ...]
    needs: tuple[tuple[str, tuple[str, ...]], ...]  # duty -> the dropped atoms that give it


@dataclass(frozen=True)
class Run:
    """One run record, checked: the values the table needs, per run."""

    path: str  # as shown to the user
    stem: str  # the record's file name without .json
    scenario: str
    strategy: str
    budget: int
    seed: int
    crashes: tuple[Crash, ...]
    ds: float | None  # mean over the controlled vehicles
    ul_sr: float | None  # mean over the vehicles that have one
    dl_sr: float | None
    min_gap: float | None  # [m]
    failures: tuple[Failure, ...]

    @property
    def collisions(self) -> int:
        """Distinct collisions: a crash of two connected vehicles is in the record once for
        each of them, and counts once."""
        return len({(frozenset((c.vehicle, c.partner)), c.time) for c in self.crashes})

    @property
    def key(self) -> tuple[str, str, int, int]:
        return (self.scenario, self.strategy, self.budget, self.seed)


def _is_num(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _is_int(x: object) -> bool:
    return isinstance(x, int) and not isinstance(x, bool) and x >= 0


def _is_unit(x: object) -> bool:
    return _is_num(x) and 0.0 <= x <= 1.0  # type: ignore[operator]


def _is_unit_or_null(x: object) -> bool:
    return x is None or _is_unit(x)


def _is_str(x: object) -> bool:
    return isinstance(x, str)


Spec = dict[str, tuple[Callable[[object], bool], str]]
TOP: Spec = {"scenario": (_is_str, "a string"), "strategy": (_is_str, "a string"),
             "budget": (_is_int, "a non-negative integer"),
             "seed": (_is_int, "a non-negative integer"),
             "collisions": (lambda x: isinstance(x, list), "a list"),
             "vehicles": (lambda x: isinstance(x, dict), "an object")}
VEHICLE: Spec = {"rc": (_is_unit, "a number in [0, 1]"), "ip": (_is_unit, "a number in [0, 1]"),
                 "ds": (_is_unit, "a number in [0, 1]"),
                 "ul_sr": (_is_unit_or_null, "a number in [0, 1] or null"),
                 "dl_sr": (_is_unit_or_null, "a number in [0, 1] or null"),
                 "bits": (_is_int, "a non-negative integer")}
COLLISION: Spec = {"vehicle": (_is_str, "a string"), "partner": (_is_str, "a string"),
                   "partner_type": (_is_str, "a string"), "time": (_is_num, "a number")}
FAILURE: Spec = {"vehicle": (_is_str, "a string"), "partner": (_is_str, "a string"),
                 "time": (_is_num, "a number"),
                 "round_time": (lambda x: x is None or _is_num(x), "a number or null"),
                 "missing": (lambda x: isinstance(x, list) and all(map(_is_str, x)),
                             "a list of strings"),
                 "needs": (lambda x: isinstance(x, dict) and all(
                     isinstance(v, list) and all(map(_is_str, v)) for v in x.values()),
                     "an object of lists of strings")}


@dataclass(frozen=True)
class _Where:
    """Where the objects of one JSON path are: the source, its keys, the fallback span."""

    src: Source
    keys: Keys
    path: tuple[str, ...]
    fallback: Span

    def key(self, key: str, nth: int = -1) -> Span:
        found = [at for k, at in self.keys.get(self.path, ()) if k == key]
        if not found:
            return self.fallback
        at = found[nth if nth < 0 else min(nth, len(found) - 1)]
        return self.src.span(at, at + len(key) + 2)


def _check(obj: dict, spec: Spec, where: _Where, noun: str, nth: Callable[[str], int]
           ) -> list[Diagnostic]:
    """A missing or mistyped field of one object, located at its key (else the fallback)."""
    missing = [repr(k) for k in spec if k not in obj]
    shape = f"a run record is {SHAPE}" if spec is TOP else \
        f"give each {noun.split()[0]} {', '.join(map(repr, spec))}"
    out = [error(CODE, f"{noun} has no {', '.join(missing)}", where.fallback, shape)] \
        if missing else []
    for key, (ok, kind) in spec.items():
        if key in obj and not ok(obj[key]):
            out.append(error(CODE, f"{key!r} of {noun} must be {kind}, not "
                                   f"{json.dumps(obj[key])}", where.key(key, nth(key)),
                             "write the record as `golsc-rules replay --out DIR` does"))
    return out


def _items(data: dict, field: str, spec: Spec, src: Source, keys: Keys, noun: str
           ) -> list[Diagnostic]:
    """Check each object of a list field (collisions, failures)."""
    where = _Where(src, keys, (field,), _Where(src, keys, (), first_char(src)).key(field))
    out: list[Diagnostic] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(data[field]):
        if not isinstance(item, dict):
            out.append(error(CODE, f"{noun} {i + 1} must be an object, not {json.dumps(item)}",
                             where.fallback, f"write {noun}s as objects with "
                             f"{', '.join(spec)}"))
            continue
        out += _check(item, spec, where, f"{noun} {i + 1}", lambda k: seen.get(k, 0))
        for k in item:
            seen[k] = seen.get(k, 0) + 1
    return out


def _diagnose(src: Source, data: object) -> list[Diagnostic]:
    """Every shape error of a parsed record."""
    if not isinstance(data, dict):
        return [error(CODE, "a run record must be a JSON object", first_char(src),
                      f"a run record is {SHAPE}")]
    keys = object_keys(src.text)
    top = _Where(src, keys, (), first_char(src))
    out = _check(data, TOP, top, "the record", lambda k: -1)
    if isinstance(data.get("vehicles"), dict):
        for name, v in data["vehicles"].items():
            at = _Where(src, keys, ("vehicles",), top.key("vehicles")).key(name)
            if not isinstance(v, dict):
                out.append(error(CODE, f"vehicle {name!r} must be an object", at,
                                 f"give {', '.join(VEHICLE)} for each vehicle"))
                continue
            out += _check(v, VEHICLE, _Where(src, keys, ("vehicles", name), at),
                          f"vehicle {name!r}", lambda k: -1)
    if isinstance(data.get("collisions"), list):
        out += _items(data, "collisions", COLLISION, src, keys, "collision")
    if "failures" in data:
        if not isinstance(data["failures"], list):
            out.append(error(CODE, '"failures" must be a list', top.key("failures"),
                             "write the failure analysis as `golsc-rules replay` does"))
        else:
            out += _items(data, "failures", FAILURE, src, keys, "failure")
    if "min_gap" in data and not (data["min_gap"] is None or _is_num(data["min_gap"])):
        out.append(error(CODE, '"min_gap" must be a number or null', top.key("min_gap"),
                         "the closest gap [m], or null"))
    return out


def _mean(values: Sequence[float | None]) -> float | None:
    vals = [v for v in values if v is not None]
    return statistics.fmean(vals) if vals else None


def _run(src: Source, stem: str, data: dict) -> Run:
    vehicles = list(data["vehicles"].values())
    crashes = tuple(Crash(c["vehicle"], c["partner"], c["partner_type"], float(c["time"]))
                    for c in data["collisions"])
    failures = tuple(Failure(f["vehicle"], f["partner"], float(f["time"]),
                             None if f["round_time"] is None else float(f["round_time"]),
                             tuple(f["missing"]),
                             tuple((d, tuple(w)) for d, w in f["needs"].items()))
                     for f in data.get("failures", ()))
    return Run(src.path, stem, data["scenario"], data["strategy"], data["budget"], data["seed"],
               crashes, _mean([v["ds"] for v in vehicles]), _mean([v["ul_sr"] for v in vehicles]),
               _mean([v["dl_sr"] for v in vehicles]), data.get("min_gap"), failures)


def parse_record(src: Source, stem: str) -> tuple[Run | None, list[Diagnostic]]:
    """One run record, or the located reasons it cannot be read (E130 for bad JSON, E170)."""
    try:
        data = json.loads(src.text)
    except json.JSONDecodeError as exc:
        return None, [error("E130", f"malformed JSON: {exc.msg}", src.span(exc.pos, exc.pos + 1),
                            "a run record is the JSON `golsc-rules replay --out DIR` writes")]
    diags = _diagnose(src, data)
    return (None, diags) if diags else (_run(src, stem, data), [])


def records_folder(folder: Path) -> Path:
    """DIR/records when it exists (what `replay --out DIR` writes), else DIR itself."""
    return folder / "records" if (folder / "records").is_dir() else folder


def load_runs(folder: Path, display: Callable[[Path], str] = str) -> tuple[Run, ...]:
    """Every record under the folder, sorted (scenario, strategy, k, seed); GolscError with
    every problem found (in every file) otherwise."""
    if not folder.is_dir():
        what = "is not a folder" if folder.exists() else "does not exist"
        raise GolscError(error("E110", f"{display(folder)} {what}", None,
                               "give the folder `golsc-rules replay --out DIR` wrote"))
    files = sorted(records_folder(folder).glob("*.json"))
    if not files:
        raise GolscError(error("E110", f"no run records in {display(folder)} (no "
                               f"{display(folder / 'records')}/*.json, no *.json)", None,
                               "write them with `golsc-rules replay ... --out DIR`"))
    runs: list[Run] = []
    diags: list[Diagnostic] = []
    first: dict[tuple[str, str, int, int], str] = {}
    for path in files:
        src, d = read_source_file(path, display(path))
        run, more = (None, d) if src is None else parse_record(src, path.stem)
        diags += more
        if run is None:
            continue
        if run.key in first and src is not None:
            diags.append(error(CODE, f"run {run.stem} is also recorded in {first[run.key]}",
                               first_char(src), "keep one record per scenario, strategy, k "
                               "and seed"))
            continue
        first[run.key] = run.path
        runs.append(run)
    if diags:
        raise GolscError(diags)
    return tuple(sorted(runs, key=lambda r: (r.scenario, _strategy_rank(r.strategy),
                                              r.budget, r.seed)))


def _strategy_rank(strategy: str) -> tuple[int, str]:
    return (STRATEGIES.index(strategy) if strategy in STRATEGIES else len(STRATEGIES), strategy)


# ---- the table ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Stat:
    """Mean and sample standard deviation over seeds (None: no value, or a single one)."""

    mean: float | None
    std: float | None
    n: int


def stat(values: Sequence[float | None]) -> Stat:
    vals = [float(v) for v in values if v is not None]
    if not vals:
        return Stat(None, None, 0)
    return Stat(statistics.fmean(vals), statistics.stdev(vals) if len(vals) > 1 else None,
                len(vals))


@dataclass(frozen=True)
class Row:
    """One line of the results table: a scenario, a strategy and a budget k, over seeds."""

    scenario: str
    strategy: str
    k: int
    seeds: tuple[int, ...]
    ul_sr: Stat
    dl_sr: Stat
    ds: Stat
    collisions: Stat  # distinct collisions per run
    total_collisions: int
    runs_with_collision: int


def table(runs: Sequence[Run]) -> tuple[Row, ...]:
    """The rows, in the order of the (sorted) runs."""
    groups: dict[tuple[str, str, int], list[Run]] = {}
    for r in runs:
        groups.setdefault((r.scenario, r.strategy, r.budget), []).append(r)
    return tuple(Row(s, st, k, tuple(r.seed for r in rs), stat([r.ul_sr for r in rs]),
                     stat([r.dl_sr for r in rs]), stat([r.ds for r in rs]),
                     stat([r.collisions for r in rs]), sum(r.collisions for r in rs),
                     sum(r.collisions > 0 for r in rs))
                 for (s, st, k), rs in groups.items())


SPREAD_NOTE = ("Each cell is the mean over seeds ± the sample standard deviation (n - 1; no "
               "spread for a single seed). SR is per run the mean over the connected vehicles "
               "that had relevant atoms; DS the mean over the connected vehicles; collisions "
               "are distinct crashes per run (one between two connected vehicles counts once).")
HEADER = ("scenario", "strategy", "k", "seeds", "uplink SR [%]", "downlink SR [%]", "DS",
          "collisions per run", "collisions (runs)")


def _cell(s: Stat, scale: float, digits: int) -> str:
    if s.mean is None:
        return "-"
    text = f"{scale * s.mean:.{digits}f}"
    return text if s.std is None else f"{text} ± {scale * s.std:.{digits}f}"


def cells(row: Row) -> tuple[str, ...]:
    """The row as the Markdown and HTML tables show it."""
    return (row.scenario, row.strategy, str(row.k), str(len(row.seeds)),
            _cell(row.ul_sr, 100, 1), _cell(row.dl_sr, 100, 1), _cell(row.ds, 1, 3),
            _cell(row.collisions, 1, 2), f"{row.total_collisions} ({row.runs_with_collision})")


def markdown(rows: Sequence[Row]) -> str:
    """results.md: the table, with what its numbers are."""
    lines = ["# Replay results", "", SPREAD_NOTE, "",
             "| " + " | ".join(HEADER) + " |", "|" + "---|" * len(HEADER)]
    lines += ["| " + " | ".join(cells(r)) + " |" for r in rows]
    return "\n".join(lines) + "\n"


CSV_HEADER = ("scenario", "strategy", "k", "seeds", "ul_sr_mean", "ul_sr_std", "dl_sr_mean",
              "dl_sr_std", "ds_mean", "ds_std", "collisions_mean", "collisions_std",
              "collisions_total", "runs_with_collision")


def _num(x: float | None) -> str:
    return "" if x is None else f"{x:.6g}"


def csv_text(rows: Sequence[Row]) -> str:
    """results.csv: one line per row, SR and DS as fractions, empty for no value."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_HEADER)
    for r in rows:
        w.writerow([r.scenario, r.strategy, r.k, len(r.seeds),
                    *(_num(x) for s in (r.ul_sr, r.dl_sr, r.ds, r.collisions)
                      for x in (s.mean, s.std)), r.total_collisions, r.runs_with_collision])
    return buf.getvalue()


# ---- the plots ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Plot:
    """One PNG: its file name, its title and the statistic of a row it shows."""

    file: str
    title: str
    value: Callable[[Row], Stat]


PLOTS = (Plot("ds.png", "driving score DS", lambda r: r.ds),
         Plot("collisions.png", "collisions per run", lambda r: r.collisions),
         Plot("uplink_sr.png", "uplink SR", lambda r: r.ul_sr),
         Plot("downlink_sr.png", "downlink SR", lambda r: r.dl_sr))


def plot_size(rows: Sequence[Row]) -> tuple[int, int]:
    """[px] width and height of every plot: one panel per scenario, three to a row."""
    n = len(dict.fromkeys(r.scenario for r in rows))
    cols = min(n, PANELS_PER_ROW)
    return round(PANEL_W * cols * DPI), round(PANEL_H * math.ceil(n / cols) * DPI)


def plot_png(rows: Sequence[Row], plot: Plot) -> bytes:
    """A PNG of one metric against k, a line per strategy (bars where a scenario has one k),
    error bars one standard deviation; no date or version in the file, so the bytes repeat."""
    import matplotlib.style
    from matplotlib.figure import Figure

    scenarios = list(dict.fromkeys(r.scenario for r in rows))
    cols = min(len(scenarios), PANELS_PER_ROW)
    width, height = plot_size(rows)
    with matplotlib.style.context("default"):
        fig = Figure(figsize=(width / DPI, height / DPI), dpi=DPI)
        w_in, h_in = width / DPI, height / DPI  # fixed margins [in]: faster than a layout engine
        axes = fig.subplots(math.ceil(len(scenarios) / cols), cols, squeeze=False, gridspec_kw={
            "left": 0.55 / w_in, "right": 1 - 0.15 / w_in, "bottom": 0.5 / h_in,
            "top": 1 - 0.6 / h_in, "wspace": 0.3, "hspace": 0.5}).ravel()
        for ax, name in zip(axes, scenarios):
            _panel(ax, [r for r in rows if r.scenario == name], plot)
            ax.set_title(name, fontsize=9)
        for ax in axes[len(scenarios):]:
            ax.set_visible(False)
        fig.suptitle(plot.title, fontsize=10)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    return buf.getvalue()


def _color(strategy: str) -> str:
    return f"C{_strategy_rank(strategy)[0] % 10}"


def _panel(ax, rows: Sequence[Row], plot: Plot) -> None:  # type: ignore[no-untyped-def]
    strategies = sorted(dict.fromkeys(r.strategy for r in rows), key=_strategy_rank)
    ks = sorted({r.k for r in rows})
    if len(ks) == 1:  # a single budget: a bar per strategy
        stats = [plot.value(next(r for r in rows if r.strategy == s)) for s in strategies]
        ax.bar(range(len(strategies)), [s.mean or 0.0 for s in stats],
               yerr=[s.std or 0.0 for s in stats], color=[_color(s) for s in strategies],
               capsize=3)
        ax.set_xticks(range(len(strategies)), strategies, fontsize=8)
        ax.set_xlabel(f"strategy (k = {ks[0]})", fontsize=8)
        return
    for s in strategies:
        mine = sorted((r for r in rows if r.strategy == s), key=lambda r: r.k)
        pts = [(r.k, plot.value(r)) for r in mine if plot.value(r).mean is not None]
        ax.errorbar([k for k, _ in pts], [st.mean for _, st in pts],
                    yerr=[st.std or 0.0 for _, st in pts], marker="o", capsize=3,
                    color=_color(s), label=s)
    ax.set_xticks(ks)
    ax.set_xlabel("budget k [atoms]", fontsize=8)
    ax.legend(fontsize=7)


# ---- the page ----------------------------------------------------------------------------------
STYLE = ("body{font-family:sans-serif;margin:2em;max-width:80em}"
         "table{border-collapse:collapse}td,th{border:1px solid #999;padding:.2em .5em}"
         "td{text-align:right}td:nth-child(-n+2){text-align:left}img{max-width:100%}"
         "section{border-top:1px solid #ccc;margin-top:1em}code{font-size:90%}")
NO_ANIMATION = ("no animation: `golsc-rules replay ... --out ROOT --gif ROOT` writes one; a "
                "file {file} would be shown here")


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _table_html(rows: Sequence[Row]) -> list[str]:
    out = ['<table id="results">', "<thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in HEADER)
           + "</tr></thead>", "<tbody>"]
    out += ["<tr>" + "".join(f"<td>{_e(c)}</td>" for c in cells(r)) + "</tr>" for r in rows]
    return out + ["</tbody>", "</table>"]


def _failure_html(f: Failure) -> list[str]:
    head = f"{_e(f.vehicle)} with {_e(f.partner)} at {f.time:g} s: "
    if not f.missing:
        return [f"<li>{head}it held every duty the full information gave it: the cause is not "
                "what was shared (the policy, or the corpus)</li>"]
    when = "" if f.round_time is None else f"in the round at {f.round_time:g} s "
    out = [f"<li>{head}{when}it lacked "
           + ", ".join(f"<code>{_e(m)}</code>" for m in f.missing) + "<ul>"]
    for duty, why in f.needs:
        out.append(f"<li><code>{_e(duty)}</code> needed the dropped atoms: "
                   + ", ".join(f"<code>{_e(w)}</code>" for w in why) + "</li>")
    return out + ["</ul></li>"]


def _run_html(run: Run, record: str, animation: str | None, animation_file: str) -> list[str]:
    gap = "-" if run.min_gap is None else f"{run.min_gap:g} m"
    ds = "-" if run.ds is None else f"{run.ds:.3f}"
    out = [f'<section id="{_e(run.stem)}">',
           f"<h3>{_e(run.scenario)} / {_e(run.strategy)} / k = {run.budget} / seed "
           f"{run.seed}</h3>",
           f"<p>collisions: {run.collisions}; mean DS {ds}; closest gap {gap}; "
           f'<a href="{_e(record)}">record</a></p>']
    out.append(f'<img src="{_e(animation)}" alt="animation of {_e(run.stem)}">' if animation
               else f"<p>{_e(NO_ANIMATION.format(file=animation_file))}</p>")
    if run.crashes:
        out.append("<p>failure analysis:</p>")
        if run.failures:
            out += ["<ul>"] + [x for f in run.failures for x in _failure_html(f)] + ["</ul>"]
        else:
            out.append("<p>the record has no failure analysis</p>")
    return out + ["</section>"]


def _link(target: Path, out: Path) -> str:
    return quote(os.path.relpath(target, out).replace(os.sep, "/"))


def html_page(rows: Sequence[Row], runs: Sequence[Run], folder: Path, out: Path) -> str:
    """index.html: the table, the plots, each run with its animation (when one exists) and its
    failure analysis; no external resources, every link relative to `out`."""
    root = records_folder(folder).parent if records_folder(folder) != folder else folder
    parts = ['<!DOCTYPE html>', '<html lang="en">', '<head>', '<meta charset="utf-8">',
             "<title>golsc-rules replay report</title>", f"<style>{STYLE}</style>", "</head>",
             "<body>", "<h1>Replay report</h1>",
             f"<p>{len(runs)} runs, {len(rows)} rows. {_e(SPREAD_NOTE)} Also as "
             '<a href="results.md">results.md</a> and <a href="results.csv">results.csv</a>.</p>',
             "<h2>Results</h2>", *_table_html(rows), "<h2>Plots</h2>"]
    parts += [f'<p><img src="{p.file}" alt="{_e(p.title)} against k"></p>' for p in PLOTS]
    parts.append("<h2>Runs</h2>")
    for run in runs:
        anim = root / ANIMATION_DIR / f"{run.stem}.gif"
        record = records_folder(folder) / f"{run.stem}.json"
        parts += _run_html(run, _link(record, out), _link(anim, out) if anim.is_file() else None,
                           f"{ANIMATION_DIR}/{run.stem}.gif")
    return "\n".join(parts + ["</body>", "</html>"]) + "\n"


# ---- everything --------------------------------------------------------------------------------
def write_report(folder: Path, out: Path, runs: Sequence[Run]) -> tuple[Path, ...]:
    """Write results.md, results.csv, the plots and index.html into `out`; the files written."""
    rows = table(runs)
    out.mkdir(parents=True, exist_ok=True)
    texts = {"results.md": markdown(rows), "results.csv": csv_text(rows),
             "index.html": html_page(rows, runs, folder, out)}
    written = []
    for name, text in texts.items():
        (out / name).write_text(text, encoding="utf-8", newline="\n")
        written.append(out / name)
    for p in PLOTS:
        (out / p.file).write_bytes(plot_png(rows, p))
        written.append(out / p.file)
    return tuple(written)
