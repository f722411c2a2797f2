"""`golsc-rules prove`: the Z3 corpus checks (consistency, conflicts, redundancy, vacuity,
equivalence) with SZS verdicts, or, with `--facts SCENE GOAL`, one goal in one scene."""

from __future__ import annotations

import contextlib
import importlib
import importlib.util
import json
import math
import sys
from collections.abc import Callable, Iterator
from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from golsc_rules.cli.common import (
    EXIT_CLEAN,
    EXIT_FINDINGS,
    EXIT_USAGE,
    SESSION,
    ExtendRulesOpt,
    ExtendVocabOpt,
    RulesOpt,
    VocabOpt,
    load_corpus_or_exit,
    session_config,
    source_lookup,
    usage_error,
)

_BOUNDED = frozenset({"conflicts", "redundancy", "vacuity"})  # the ground encoding's checks
CHECK_NAMES = ("consistency", "conflicts", "redundancy", "vacuity", "equivalence")
# R406 (the two forms' IRs differ) is what the equivalence check decides semantically.
_TOLERATED = frozenset({"R406"})


class ProveFormat(str, Enum):
    text = "text"
    json = "json"


def register(app: typer.Typer) -> None:
    """Add the `prove` command."""
    app.command("prove")(prove)


def prove(goal: Annotated[str | None, typer.Argument(
              help="With --facts: the conclusion to prove in the scene, e.g. "
                   "'MustYield(v1, p1)'.", show_default=False)] = None,
          check: Annotated[list[str] | None, typer.Option(
              "--check", help="consistency, conflicts, redundancy, vacuity, equivalence or all "
              "(repeatable, comma-separated).", show_default=False)] = None,
          facts: Annotated[Path | None, typer.Option(
              "--facts", help="A scene file (JSON): prove GOAL in it instead of checking the "
              "corpus.", show_default=False)] = None,
          timeout: Annotated[float | None, typer.Option(
              "--timeout", help="Seconds per solver call (default 10; none with --rlimit "
              "alone).", show_default=False)] = None,
          rlimit: Annotated[int | None, typer.Option(
              "--rlimit", help="Z3's resource limit per solver call: a budget that gives the "
              "same verdicts on every run and machine (docs/prove.md).",
              show_default=False)] = None,
          bound: Annotated[int | None, typer.Option(
              "--bound", help="Entities in the bounded (ground) encoding (default 4).",
              show_default=False)] = None,
          output_format: Annotated[ProveFormat, typer.Option(
              "--format", help="Output format.")] = ProveFormat.text,
          rules: RulesOpt = None, vocab: VocabOpt = None, extend_rules: ExtendRulesOpt = None,
          extend_vocab: ExtendVocabOpt = None) -> None:
    """Check the corpus with Z3. Exit 0 when every check passes, 1 on findings or unknowns."""
    config = session_config()  # the command line's values win over the config file's
    bound = bound if bound is not None else config.bound or 4
    if timeout is None and rlimit is None:
        timeout, rlimit = config.timeout, config.rlimit
    if (timeout is not None and timeout <= 0) or bound < 1 or \
            (rlimit is not None and rlimit < 1):
        usage_error("--timeout must be positive, --rlimit and --bound at least 1")
    from golsc_rules.logic.solver import DEFAULT_TIMEOUT

    if timeout is None:  # a wall clock next to --rlimit would make verdicts vary again
        timeout = DEFAULT_TIMEOUT if rlimit is None else math.inf
    corpus = load_corpus_or_exit(rules, vocab, _TOLERATED, extend_rules, extend_vocab,
                                 "" if facts is not None else "checking")
    if facts is not None:
        if rlimit is not None:
            usage_error("--rlimit is for the corpus checks; use --timeout with --facts")
        raise typer.Exit(_goal(corpus, facts, goal, output_format.value, timeout))
    if goal is not None:
        usage_error(f"unexpected argument {goal!r}: a goal needs --facts SCENE.json")
    from golsc_rules.logic.cache import open_cache
    from golsc_rules.logic.checks import run_checks
    from golsc_rules.logic.context import Options

    options = Options(timeout=timeout, bound=bound, rlimit=rlimit or 0)
    cache = open_cache(corpus.vocabulary, bound, timeout, rlimit or 0)
    with _progress() as progress:
        report = run_checks(corpus, _checks(check), options, cache, progress)
    if cache is not None and SESSION.get("verbose"):
        typer.echo(f"verdict cache: {cache.stats.hits} reused, {cache.stats.decided} decided "
                   f"({cache.path})", err=True)
    if output_format is ProveFormat.json:
        typer.echo(json.dumps(report.to_json(), indent=2))
    else:
        _text(report, source_lookup(corpus))
    raise typer.Exit(EXIT_CLEAN if report.passed else EXIT_FINDINGS)


@contextlib.contextmanager
def _progress() -> Iterator[Callable[[str], None] | None]:
    """A rich spinner on standard error saying what is being decided, on a terminal only."""
    if not sys.stderr.isatty():
        yield None
        return
    from rich.console import Console

    with Console(stderr=True).status("prove: loading the encodings") as status:
        yield lambda message: status.update(f"prove: {message}")


def _checks(given: list[str] | None) -> tuple[str, ...]:
    names = [n.strip() for v in (given or ["all"]) for n in v.split(",") if n.strip()]
    bad = [n for n in names if n not in (*CHECK_NAMES, "all")]
    if bad:
        usage_error(f"unknown check: {', '.join(bad)}", f"the checks are: {', '.join(CHECK_NAMES)}, all")
    return CHECK_NAMES if "all" in names else tuple(n for n in CHECK_NAMES if n in names)


def _goal(corpus, facts: Path, goal: str | None, output_format: str,  # type: ignore[no-untyped-def]
          timeout: float) -> int:
    if goal is None:
        usage_error("--facts needs a GOAL, e.g. golsc-rules prove --facts scene.json "
               "'MustYield(v1, p1)'")
    name = "golsc_rules.cli.prove_goal"
    if importlib.util.find_spec(name) is None:
        typer.echo("error: proving a goal in a scene is not available in this build "
                   "(golsc_rules.cli.prove_goal is missing)", err=True)
        typer.echo("  help: run `golsc-rules prove` without --facts for the corpus checks, or "
                   "`golsc-rules closure --facts SCENE` for what a scene entails", err=True)
        return EXIT_USAGE
    run_goal = importlib.import_module(name).run_goal
    return int(run_goal(corpus, facts, goal, output_format, timeout))


def _text(report, lookup) -> None:  # type: ignore[no-untyped-def]
    from golsc_rules.errors import Diagnostic, Severity
    from golsc_rules.lint.registry import all_rules
    from golsc_rules.lint.render import render_text

    severity = {code: r.severity for code, r in all_rules().items()}
    for result in report.results:
        for f in (*result.findings, *result.unknown):
            span = next((s for s in f.spans if s is not None), None)
            diag = Diagnostic(f.code, severity.get(f.code, Severity.ERROR), f.message, span)
            typer.echo(render_text([diag], lookup))  # as `lint --deep` shows it
            typer.echo(f"  verdict: {f.verdict.describe()}")
            if f.witness is not None:
                typer.echo(f"  witness: {json.dumps(f.witness.to_json())}")
            if f.help:
                typer.echo(f"  help: {f.help}")
    for result in report.results:
        typer.echo(f"{result.check:<12} {result.status:<8} {result.asked:>5} asked  "
                   f"{len(result.findings)} findings  {len(result.unknown)} unknown  "
                   f"{result.encoding}")
        for note in result.notes:
            typer.echo(f"  note: {note}")
        for r in result.resolved:
            typer.echo(f"  resolved by priority: {r}")
    word = "passed" if report.passed else ("unknown" if not any(r.findings for r in
                                                                report.results) else "failed")
    bounded = [r for r in report.results if r.check in _BOUNDED]
    if report.passed and bounded:  # a bounded pass is no proof about bigger scenes
        k = bounded[0].encoding.split()[2]
        word += f" up to {k} entit{'y' if k == '1' else 'ies'}"
    typer.echo(f"{report.rules} rules: {word}")
