"""`golsc-rules report DIR`: the results table, plots and HTML page of the run records that
`golsc-rules replay --out DIR` wrote (issue 8); the work is in golsc_rules/report.py."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from golsc_rules.cli.common import EXIT_USAGE, plural, print_diagnostics, usage_error
from golsc_rules.errors import GolscError


def register(app: typer.Typer) -> None:
    """Add the `report` command."""
    app.command("report")(report)


def report(folder: Annotated[Path, typer.Argument(
               help="The folder `golsc-rules replay --out DIR` wrote (its records/*.json), or "
               "a folder of records.", show_default=False)],
           out: Annotated[Optional[Path], typer.Option(
               "--out", help="Write the report here instead of into DIR.",
               show_default=False)] = None) -> None:
    """Summarise replay records: results.md and results.csv (per scenario, strategy and k:
    uplink and downlink SR, DS, collisions, mean ± standard deviation over seeds), PNG plots
    against k, and index.html with the table, the plots and each run's failure analysis."""
    import importlib.util

    from golsc_rules import report as R
    from golsc_rules.ir.corpus import display_path

    target = out if out is not None else folder
    if target.exists() and not target.is_dir():
        usage_error(f"--out {target} is a file", "give a folder (it is created if missing)")
    try:
        runs = R.load_runs(folder, display_path)
    except GolscError as exc:
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None
    if importlib.util.find_spec("matplotlib") is None:  # the plots: part of the sim extra
        usage_error("the report's plots need matplotlib, which is not installed",
                    "install the sim extra: pip install '.[sim]'")
    written = R.write_report(folder, target, runs)
    typer.echo(R.markdown(R.table(runs)).rstrip("\n"))
    typer.echo("")
    typer.echo(f"read {plural(len(runs), 'record')}; wrote "
               f"{', '.join(p.name for p in written)} to {display_path(target)}")
