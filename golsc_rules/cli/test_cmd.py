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


def test(paths: PathsArg = None, rules: RulesOpt = None, vocab: VocabOpt = None,
         verbose: Annotated[bool, typer.Option("--verbose", "-v", help="Also show the proof "
                                               "of every goal that passes.")] = False,
         junit: Annotated[Path | None, typer.Option(
             "--junit", help="Also write the results as JUnit XML to this file.")] = None,
         output_format: Annotated[TestFormat, typer.Option(
             "--format", help="Output format.")] = TestFormat.text,
         extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Run regression cases: a scene, goals that must (`expect`, optionally `by` rules) or must
    not (`reject`) follow. Exit 0 all pass, 1 a failure, 2 bad input."""
    from golsc_rules.testing import report, run_suite

    corpus, engine = _engine(rules, vocab, extend_rules, extend_vocab)
    cases = _cases(paths, corpus)
    result = run_suite(engine, cases, [r.id for r in corpus.rules])
    if junit is not None:
        try:
            junit.write_text(report.render_junit(result), encoding="utf-8")
        except OSError as exc:
            typer.echo(f"error: cannot write {junit}: {exc.strerror}", err=True)
            raise typer.Exit(EXIT_USAGE) from None
    if output_format is TestFormat.json:
        typer.echo(report.render_json(result))
    else:
        typer.echo(report.render_text(result, verbose))
    raise typer.Exit(EXIT_FINDINGS if result.failed else EXIT_CLEAN)
