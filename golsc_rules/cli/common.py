"""What the commands share: exit codes, the --rules/--vocab options, printing diagnostics with
their source lines, and loading a corpus or a scene or exiting with the right code."""

from __future__ import annotations

from collections.abc import Callable, Collection
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, NoReturn, Optional, TypeVar

import typer

from golsc_rules.errors import Diagnostic, GolscError, Severity, error

if TYPE_CHECKING:
    from golsc_rules.ir.corpus import Corpus
    from golsc_rules.ir.rounds import Round
    from golsc_rules.ir.scene import Scene
    from golsc_rules.ir.vocabulary import Vocabulary
    from golsc_rules.syntax.english import EnglishGrammar
    from golsc_rules.syntax.source import Source

EXIT_CLEAN, EXIT_FINDINGS, EXIT_USAGE = 0, 1, 2
T = TypeVar("T")

RulesOpt = Annotated[Optional[list[Path]], typer.Option(
    "--rules", help="Rule files or folders (default: the bundled corpus).", show_default=False)]
VocabOpt = Annotated[Optional[list[Path]], typer.Option(
    "--vocab", help="Vocabulary files or folders (default: those found with the rules, else the "
    "bundled vocabulary).", show_default=False)]


def source_lookup(corpus: Corpus | None = None, sources: dict[str, Source] | None = None
                  ) -> Callable[[str], Source | None]:
    """path -> its source text, for showing the line of a diagnostic: the corpus's files, the
    `sources` given (texts that are not files, like a goal), else read once and cached."""
    from golsc_rules.syntax.source import read_source

    cache: dict[str, Source | None] = dict(sources or {})

    def find(path: str) -> Source | None:
        src = corpus.source(path) if corpus is not None else None
        if src is not None:
            return src
        if path not in cache:
            try:
                cache[path] = read_source(Path(path), path)
            except (GolscError, OSError):
                cache[path] = None
        return cache[path]

    return find


def print_diagnostics(diags: list[Diagnostic], corpus: Corpus | None = None,
                      sources: dict[str, Source] | None = None) -> None:
    """Diagnostics with their source lines and carets, to standard error."""
    from golsc_rules.lint.render import render_text

    typer.echo(render_text(sorted(diags, key=Diagnostic.sort_key),
                           source_lookup(corpus, sources)), err=True)


def plural(n: int, word: str) -> str:
    """`1 atom`, `2 atoms`, `1 duty`, `3 duties`."""
    if n == 1:
        return f"1 {word}"
    return f"{n} {word[:-1]}ies" if word.endswith("y") else f"{n} {word}s"


def usage_error(message: str, help_: str = "") -> NoReturn:
    """A mistake on the command line: `error: ...`, a `help:` line, exit 2."""
    typer.echo(f"error: {message}", err=True)
    if help_:
        typer.echo(f"  help: {help_}", err=True)
    raise typer.Exit(EXIT_USAGE)


def load_corpus_or_exit(rules: Optional[list[Path]], vocab: Optional[list[Path]],
                        tolerated: Collection[str] = ()) -> Corpus:
    """The corpus, or exit 2 (bad input, docs/cli.md) for unreadable paths and for errors in
    the rules or the vocabulary, shown with their source lines. Only `lint` reports such
    errors as findings; for every other command the corpus is an input it cannot use."""
    from golsc_rules.ir.corpus import load_corpus

    try:
        corpus, diags = load_corpus(rules, vocab)
    except GolscError as exc:
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None
    errors = [d for d in diags if d.severity == Severity.ERROR and d.code not in tolerated]
    if errors:
        n = len(errors)
        typer.echo(f"error: the rules have {plural(n, 'error')} "
                   "(`golsc-rules lint` checks them):", err=True)
        print_diagnostics(errors, corpus)
        raise typer.Exit(EXIT_USAGE)
    return corpus


def load_vocabulary_or_exit(vocab: Optional[list[Path]]) -> tuple[Vocabulary, EnglishGrammar]:
    """The vocabulary files given (default: the bundled ones) and their English grammar, or
    exit 2 with the vocabulary's errors: for commands that need no rules (`facts`)."""
    from golsc_rules.ir.corpus import display_path, find_files
    from golsc_rules.ir.vocabulary import build_vocabulary
    from golsc_rules.resources import corpus_dir
    from golsc_rules.syntax.english import build_english

    missing = [p for p in vocab or [] if not p.exists()]
    files = find_files(vocab or [corpus_dir()], ".vocab")
    if missing or not files:
        print_diagnostics([error("E110", f"no such file or folder: {p}", None, "check the path")
                           for p in missing] or
                          [error("E110", "no .vocab files found in "
                                 f"{', '.join(map(str, vocab or []))}", None,
                                 "pass vocabulary files or a folder that holds some")])
        raise typer.Exit(EXIT_USAGE)
    vocabulary, diags = build_vocabulary(files, {p: display_path(p) for p in files})
    errors = [d for d in diags if d.severity == Severity.ERROR]
    try:
        english = build_english(vocabulary)
    except GolscError as exc:
        errors += exc.diagnostics
    if errors:
        typer.echo("error: the vocabulary has errors (`golsc-rules lint` checks it):", err=True)
        print_diagnostics(errors)
        raise typer.Exit(EXIT_USAGE)
    return vocabulary, english


def load_scene_or_exit(path: Path, corpus: Corpus) -> Scene:
    """A scene file checked against the corpus's vocabulary, or exit 2 with its diagnostics."""
    from golsc_rules.ir.scene import load_scene

    return _load_or_exit(load_scene, path, corpus)


def load_round_or_exit(path: Path, corpus: Corpus) -> Round:
    """A round file checked against the corpus's vocabulary, or exit 2 with its diagnostics."""
    from golsc_rules.ir.rounds import load_round

    return _load_or_exit(load_round, path, corpus)


def _load_or_exit(load: Callable[..., tuple[T | None, list[Diagnostic]]], path: Path,
                  corpus: Corpus) -> T:
    from golsc_rules.ir.corpus import display_path

    found, diags = load(path, corpus.vocabulary, display_path(path))
    if found is None:
        print_diagnostics(diags or [])
        raise typer.Exit(EXIT_USAGE)
    return found
