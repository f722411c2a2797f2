"""What the commands share: exit codes, the --rules/--vocab/--extend-* options, the project
configuration (golsc_rules/config.py), printing diagnostics with their source lines, and
loading a corpus or a scene or exiting with the right code."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Collection
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn, Optional, TypeVar

import typer

from golsc_rules.errors import Diagnostic, GolscError, Severity, error

if TYPE_CHECKING:
    from golsc_rules.config import Config, CorpusChoice
    from golsc_rules.ir.corpus import Corpus
    from golsc_rules.ir.rules import Rule
    from golsc_rules.ir.rounds import Round
    from golsc_rules.ir.scene import Scene
    from golsc_rules.ir.vocabulary import Vocabulary
    from golsc_rules.syntax.english import EnglishGrammar
    from golsc_rules.syntax.source import Source

EXIT_CLEAN, EXIT_FINDINGS, EXIT_USAGE = 0, 1, 2
T = TypeVar("T")

def flag(*decls: str, **kw: Any) -> Any:
    """A boolean option: help shows no `<bool>` placeholder."""
    return typer.Option(*decls, metavar="", **kw)


RulesOpt = Annotated[Optional[list[Path]], typer.Option(
    "--rules", metavar="PATH",
    help="Rule files or folders, instead of the configured or bundled corpus.",
    show_default=False)]
VocabOpt = Annotated[Optional[list[Path]], typer.Option(
    "--vocab", metavar="PATH",
    help="Vocabulary files or folders (default: the configured ones, else those found "
    "with the rules, else the bundled vocabulary).", show_default=False)]
ExtendRulesOpt = Annotated[Optional[list[Path]], typer.Option(
    "--extend-rules", metavar="PATH",
    help="Rule files or folders added to the corpus (the configured or "
    "bundled one), to check or use them together.", show_default=False)]
ExtendVocabOpt = Annotated[Optional[list[Path]], typer.Option(
    "--extend-vocab", metavar="PATH",
    help="Vocabulary files or folders added to the corpus's vocabulary.",
    show_default=False)]

SMALL_CORPUS = 10  # [rules] fewer, without the bundled corpus, and a corpus check means little

# Per invocation, set by the main callback: --verbose, --config FILE, --isolated, and the
# configuration once found.
SESSION: dict[str, object] = {"verbose": False, "config_file": None, "isolated": False,
                              "config": None}


def session_config() -> Config:
    """The project configuration (found from the working folder up, or --config), read once
    per invocation; a mistake in it is bad input: exit 2, located."""
    from golsc_rules.config import Config, discover, load_config

    found = SESSION.get("config")
    if isinstance(found, Config):
        return found
    given = SESSION.get("config_file")
    try:
        if SESSION.get("isolated"):
            config = Config()
        elif isinstance(given, Path):
            if not given.is_file():
                usage_error(f"no such config file: {given}", "check the path given to --config")
            config = load_config(given)
        else:
            config = discover()
    except GolscError as exc:
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None
    SESSION["config"] = config
    return config


def corpus_choice(rules: Optional[list[Path]], vocab: Optional[list[Path]],
                  extend_rules: Optional[list[Path]] = None,
                  extend_vocab: Optional[list[Path]] = None) -> CorpusChoice:
    """The rule and vocabulary paths a command reads: its options over the configuration."""
    from golsc_rules.config import choose_corpus

    missing = [p for p in [*(extend_rules or []), *(extend_vocab or [])] if not p.exists()]
    if missing:
        print_diagnostics([error("E110", f"no such file or folder: {p}", None, "check the path")
                           for p in missing])
        raise typer.Exit(EXIT_USAGE)
    return choose_corpus(session_config(), rules, vocab, extend_rules, extend_vocab)


def say_corpus(choice: CorpusChoice, corpus: Corpus | None = None) -> None:
    """Under --verbose: one line on stderr naming what was read (and the config file)."""
    if not SESSION.get("verbose"):
        return
    from golsc_rules.ir.cache import last_outcome

    how = {"hit": "from the cache", "miss": "parsed, now cached", "off": "parsed, cache off",
           "uncacheable": "parsed"}.get(last_outcome(), "parsed")
    size = f"{plural(len(corpus.rules), 'rule')} ({how}); " if corpus else ""
    typer.echo(f"corpus: {size}{choice.origin}", err=True)


def warn_small_corpus(choice: CorpusChoice, corpus: Corpus, what: str) -> None:
    """A check on a handful of rules without the bundled corpus decides nothing about the
    corpus: say so, and how to check them against it (stderr; not a failure)."""
    if choice.bundled or len(corpus.rules) >= SMALL_CORPUS:
        return
    n = plural(len(corpus.rules), "rule")
    typer.echo(f"warning: {what} {n} on {'its' if len(corpus.rules) == 1 else 'their'} own, "
               "not against the bundled corpus", err=True)
    typer.echo("  help: `--extend-rules FILE` adds rule files to the bundled corpus instead of "
               "replacing it (docs/cli.md)", err=True)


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

    colour = use_colour(sys.stderr)
    typer.echo(render_text(sorted(diags, key=Diagnostic.sort_key),
                           source_lookup(corpus, sources), colour=colour),
               err=True, color=colour)


def use_colour(stream: object) -> bool:
    """Colour for a terminal only: never in a pipe or a file, never with NO_COLOR set
    (no-color.org), always with FORCE_COLOR set."""
    if os.environ.get("NO_COLOR"):
        return False
    if os.environ.get("FORCE_COLOR"):
        return True
    isatty = getattr(stream, "isatty", None)
    return bool(isatty and isatty())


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


OWN_RULE_HELP = ("for a rule of your own, `--extend-rules FILE` adds its file to the corpus; "
                 "`--rules FILE` reads only that file")


def find_rule_or_exit(corpus: Corpus, rule_id: str, own_corpus: bool = False) -> Rule:
    """The rule with this id: the exact id first, else the one id equal to it ignoring case
    (`rw-008`); otherwise exit 2 with the near ids and, on the default corpus, how to add a
    rule of one's own (`own_corpus`: the user passed --rules or --extend-rules)."""
    import difflib

    exact = corpus.rule(rule_id)
    if exact is not None:
        return exact
    folded = [r for r in corpus.rules if r.id.casefold() == rule_id.casefold()]
    if len(folded) == 1:
        return folded[0]
    ids = [r.id for r in corpus.rules]
    near = [r.id for r in folded] or difflib.get_close_matches(rule_id.upper(), ids, n=3)
    usage_error(f"no rule {rule_id}" + (f"; did you mean {', '.join(near)}?" if near else ""),
                "" if own_corpus else OWN_RULE_HELP)


def load_corpus_or_exit(rules: Optional[list[Path]], vocab: Optional[list[Path]],
                        tolerated: Collection[str] = (),
                        extend_rules: Optional[list[Path]] = None,
                        extend_vocab: Optional[list[Path]] = None,
                        small_check: str = "") -> Corpus:
    """The corpus, or exit 2 (bad input, docs/cli.md) for unreadable paths and for errors in
    the rules or the vocabulary, shown with their source lines. Only `lint` reports such
    errors as findings; for every other command the corpus is an input it cannot use.
    `small_check` names a corpus check, for the small-corpus warning."""
    from golsc_rules.ir.corpus import load_corpus

    choice = corpus_choice(rules, vocab, extend_rules, extend_vocab)
    try:
        corpus, diags = load_corpus(choice.rule_paths(), choice.vocab_paths())
    except GolscError as exc:
        say_corpus(choice)
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None
    say_corpus(choice, corpus)
    if small_check:
        warn_small_corpus(choice, corpus, small_check)
    errors = [d for d in diags if d.severity == Severity.ERROR and d.code not in tolerated]
    if errors:
        n = len(errors)
        typer.echo(f"error: the rules have {plural(n, 'error')} "
                   "(`golsc-rules lint` checks them):", err=True)
        print_diagnostics(errors, corpus)
        raise typer.Exit(EXIT_USAGE)
    return corpus


def load_vocabulary_or_exit(vocab: Optional[list[Path]],
                            extend_vocab: Optional[list[Path]] = None
                            ) -> tuple[Vocabulary, EnglishGrammar]:
    """The vocabulary files given (default: the configured ones, else the bundled ones) and
    their English grammar, or exit 2 with the vocabulary's errors: for commands that need no
    rules (`facts`)."""
    from golsc_rules.ir.corpus import display_path, find_files
    from golsc_rules.ir.vocabulary import build_vocabulary
    from golsc_rules.resources import corpus_dir
    from golsc_rules.syntax.english import build_english

    choice = corpus_choice(None, vocab, None, extend_vocab)
    say_corpus(choice)
    vocab = choice.vocab_paths()
    if vocab is None and choice.rules is not None:  # the configured corpus's own vocabulary
        vocab = find_files(list(choice.rules), ".vocab") or None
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


def configured_rule_paths() -> list[Path]:
    """The rule paths of the configuration (corpus and extend-corpus), else the bundled
    corpus: what `lint` and `fmt` read when given no paths."""
    from golsc_rules.resources import corpus_dir

    config = session_config()
    return [*(config.corpus or ([] if config.extend_corpus else [corpus_dir()])),
            *config.extend_corpus]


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
