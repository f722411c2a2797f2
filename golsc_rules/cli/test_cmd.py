"""`golsc-rules test`: run the corpus regression cases (*.tests) and report pass/fail, the
missing step of each failure, rule coverage, and optionally a JUnit XML file."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from golsc_rules.cli.common import (
    EXIT_CLEAN,
    EXIT_FINDINGS,
    EXIT_USAGE,
    ExtendRulesOpt,
    ExtendVocabOpt,
    RulesOpt,
    VocabOpt,
    flag,
    load_corpus_or_exit,
    print_diagnostics,
)
from golsc_rules.errors import Diagnostic, GolscError, error


class TestFormat(str, Enum):
    text = "text"
    json = "json"


PathsArg = Annotated[list[Path] | None, typer.Argument(
    help="Test files (*.tests) or folders (default: the bundled suite, corpus/tests).",
    show_default=False)]
def register(app: typer.Typer) -> None:
    """Add the `test` command."""
    app.command("test")(test)


def _bad_input(diags: list[Diagnostic]) -> None:
    print_diagnostics(diags)
    raise typer.Exit(EXIT_USAGE)


def _engine(rules: list[Path] | None, vocab: list[Path] | None,  # type: ignore[no-untyped-def]
            extend_rules: list[Path] | None = None, extend_vocab: list[Path] | None = None):
    from golsc_rules.closure import compile_program

    corpus = load_corpus_or_exit(rules, vocab, (), extend_rules, extend_vocab)
    try:
        return corpus, compile_program(corpus)
    except GolscError as exc:
        _bad_input(exc.diagnostics)


def _cases(paths: list[Path] | None, corpus):  # type: ignore[no-untyped-def]
    from golsc_rules.ir.cases import load_cases
    from golsc_rules.ir.corpus import find_files
    from golsc_rules.resources import corpus_dir

    targets = paths or [corpus_dir() / "tests"]
    missing = [p for p in targets if not p.exists()]
    if missing:
        _bad_input([error("E110", f"no such file or folder: {p}", None, "check the path")
                    for p in missing])
    if not find_files(targets, ".tests"):
        _bad_input([error("E110", f"no .tests files found in {', '.join(map(str, targets))}",
                          None, "pass test files (*.tests) or a folder that holds some")])
    cases, diags = load_cases(targets, corpus.vocabulary, corpus.english,
                              {r.id for r in corpus.rules})
    if diags:
        _bad_input(diags)
    if not cases:
        _bad_input([error("E110", f"no test cases in {', '.join(map(str, targets))}", None,
                          "add a `test ID \"title\"` block with an `expect` or a `reject`")])
    return cases


def _check_junit(junit: Path | None) -> None:
    """A --junit path that cannot be written is bad input before anything runs."""
    import os

    if junit is None:
        return
    parent = junit.parent if str(junit.parent) else Path(".")
    problem = ("it is a folder" if junit.is_dir() else
               f"no such folder: {parent}" if not parent.is_dir() else
               f"the folder {parent} is not writable" if not os.access(parent, os.W_OK) else "")
    if problem:
        _bad_input([error("E110", f"cannot write the JUnit file {junit}: {problem}", None,
                          "give a file path in a folder that exists")])


def _select(cases, pattern: str | None, last_failed: bool):  # type: ignore[no-untyped-def]
    from golsc_rules.testing.select import matching, only_last_failed

    chosen = matching(cases, pattern) if pattern else list(cases)
    if pattern and not chosen:
        _bad_input([error("E110", f"no test case matches -k {pattern!r}", None,
                          "-k keeps the cases whose id or title holds the text (any case)")])
    return only_last_failed(chosen) if last_failed else chosen


def test(paths: PathsArg = None, rules: RulesOpt = None, vocab: VocabOpt = None,
         verbose: Annotated[bool, flag("--verbose", "-v", help="Also show the proof "
                                               "of every goal that passes.")] = False,
         quiet: Annotated[bool, flag("--quiet", "-q", help="Show only the failures, "
                                             "the coverage count and the summary.")] = False,
         pattern: Annotated[str | None, typer.Option(
             "-k", metavar="PATTERN", help="Run only the cases whose id or title contains "
             "PATTERN (ignoring case).", show_default=False)] = None,
         exitfirst: Annotated[bool, flag("--exitfirst", "-x", help="Stop at the "
                                                 "first failing case.")] = False,
         last_failed: Annotated[bool, flag("--lf", "--last-failed", help="Run only "
                                                   "the cases that failed last time (all when "
                                                   "none did).")] = False,
         junit: Annotated[Path | None, typer.Option(
             "--junit", help="Also write the results as JUnit XML to this file.")] = None,
         output_format: Annotated[TestFormat, typer.Option(
             "--format", help="Output format.")] = TestFormat.text,
         extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Run regression cases: a scene, goals that must (`expect`, optionally `by` rules) or must
    not (`reject`) follow. Exit 0 all pass, 1 a failure, 2 bad input."""
    from golsc_rules.ir.corpus import find_files
    from golsc_rules.testing import report, run_suite
    from golsc_rules.testing.select import coverage_rules, write_last_failed

    _check_junit(junit)
    corpus, engine = _engine(rules, vocab, extend_rules, extend_vocab)
    cases = _select(_cases(paths, corpus), pattern, last_failed)
    covered = coverage_rules(corpus.rules, find_files(paths, ".tests") if paths else [])
    result = run_suite(engine, cases, covered, exitfirst)
    write_last_failed(result, [c.case_id for c in result.cases])
    if junit is not None:
        try:
            junit.write_text(report.render_junit(result), encoding="utf-8")
        except OSError as exc:
            typer.echo(f"error: cannot write {junit}: {exc.strerror}", err=True)
            raise typer.Exit(EXIT_USAGE) from None
    if output_format is TestFormat.json:
        typer.echo(report.render_json(result))
    else:
        typer.echo(report.render_text(result, verbose, quiet, len(cases) - len(result.cases)))
    raise typer.Exit(EXIT_FINDINGS if result.failed else EXIT_CLEAN)
