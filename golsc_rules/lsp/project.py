"""Which corpus an open document belongs to, and linting that corpus with the editor's unsaved
buffers in place of the files on disk: the same runner, codes and spans as `golsc-rules lint`.
No protocol here (server.py speaks it)."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from golsc_rules.config import Config, choose_corpus, discover
from golsc_rules.errors import Diagnostic, GolscError, Span
from golsc_rules.ir.corpus import Corpus, display_path, find_files
from golsc_rules.lint.runner import lint
from golsc_rules.resources import corpus_dir

RULES, VOCAB, TESTS = ".rules", ".vocab", ".tests"
SUFFIXES = (RULES, VOCAB, TESTS)
CHAPTERS = "handbook-chapters.txt"
# folders that hold one kind of corpus file: the corpus is their parent
_PART_FOLDERS = frozenset({"rules", "vocab", "tests"})


@dataclass(frozen=True)
class Files:
    """The files of one corpus: what `load_corpus` reads, listed one by one."""

    rules: tuple[Path, ...]
    vocab: tuple[Path, ...]  # empty: the rules borrow the bundled vocabulary
    chapters: tuple[Path, ...] = ()
    config: Config = Config()  # its select, ignore and per-file-ignores apply as in `lint`

    def holds(self, path: Path) -> bool:
        return path in self.rules or path in self.vocab


@dataclass(frozen=True)
class Analysis:
    """A lint of one corpus with the open buffers: the corpus, its diagnostics, and the real
    file behind each path a span can name."""

    corpus: Corpus | None
    diagnostics: tuple[Diagnostic, ...]
    real: Mapping[str, Path] = field(default_factory=dict)
    files: Files = Files((), ())

    def path_of(self, span: Span) -> Path | None:
        """The file on disk a span is in (the document for a span in its buffer)."""
        found = self.real.get(span.path)
        if found is not None:
            return found
        return Path(span.path).resolve() if span.path else None

    def renamed(self, d: Diagnostic) -> Diagnostic:
        """The diagnostic with the copies' names in its message and help replaced by the real
        files' (`declared at FILE:LINE:COL`)."""
        from dataclasses import replace

        message, help_ = d.message, d.help
        for copy, path in self.real.items():
            if copy in message or copy in help_:
                shown = display_path(path)
                message, help_ = message.replace(copy, shown), help_.replace(copy, shown)
        return replace(d, message=message, help=help_)

    def for_file(self, path: Path) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.span is not None and self.path_of(d.span) == path]


def _config(folder: Path) -> Config:
    try:
        return discover(folder)
    except GolscError:  # a broken config is reported by the CLI; the editor falls back
        return Config()


def _listed(paths: list[Path], suffix: str) -> list[Path]:
    """What load_corpus reads of a kind: files given directly, and those below folders."""
    out = [p.resolve() for p in paths if p.is_file() and
           (p.suffix == suffix if suffix == VOCAB else p.suffix != VOCAB)]
    out += [p.resolve() for p in find_files([p for p in paths if p.is_dir()], suffix)]
    return list(dict.fromkeys(out))


def _local_root(path: Path) -> Path:
    """The corpus folder of a file: its folder, or that folder's parent for rules/, vocab/,
    tests/."""
    folder = path.parent
    return folder.parent if folder.name in _PART_FOLDERS else folder


def _chapters(roots: list[Path]) -> tuple[Path, ...]:
    return tuple(p / CHAPTERS for p in roots if (p / CHAPTERS).is_file())


def corpus_files(path: Path) -> Files:
    """The corpus a document is checked with: the one the command line would read from the
    document's folder (its config, else the bundled corpus) when that corpus holds it; else
    the corpus folder around it when that has rules or a vocabulary of its own; else the
    configured corpus with the document added, like `--extend-rules`."""
    path = path.resolve()
    config = _config(path.parent)
    choice = choose_corpus(config)
    rule_roots = choice.rule_paths() or [corpus_dir()]
    vocab_roots = choice.vocab_paths() or rule_roots
    chosen = Files(tuple(_listed(rule_roots, RULES)), tuple(_listed(vocab_roots, VOCAB)),
                   _chapters([p for p in rule_roots if p.is_dir()]), config)
    local = _local(path, config)
    if path.suffix == TESTS:
        return local if local.rules else chosen
    if chosen.holds(path):
        return chosen
    if local.vocab:
        return local
    if path.suffix == VOCAB:
        return Files(chosen.rules, (*chosen.vocab, path), chosen.chapters, config)
    return Files((*chosen.rules, path), chosen.vocab, chosen.chapters, config)


def _local(path: Path, config: Config) -> Files:
    root = _local_root(path)
    return Files(tuple(_listed([root], RULES)), tuple(_listed([root], VOCAB)), _chapters([root]),
                 config)


def analyse(files: Files, buffers: Mapping[Path, str]) -> Analysis:
    """Lint the corpus as `golsc-rules lint` does, each file with an open buffer read from the
    buffer: the files are copied to a private temporary folder (the files on disk are never
    touched) and the spans named back after the real files."""
    with tempfile.TemporaryDirectory(prefix="golsc-rules-lsp-") as tmp:
        folder = Path(tmp).resolve()
        if files.chapters:
            shutil.copyfile(files.chapters[0], folder / CHAPTERS)
        real: dict[str, Path] = {}
        rules = _place(files.rules, buffers, folder / "r", real)
        vocab = _place(files.vocab, buffers, folder / "v", real)
        if not rules:
            return Analysis(None, (), real, files)
        config = files.config
        try:
            result = lint(rules, vocab or None, list(config.select or ()),
                          list(config.ignore or ()))
        except GolscError as exc:
            return Analysis(None, tuple(exc.diagnostics), real, files)
    analysis = Analysis(result.corpus, result.diagnostics, real, files)
    kept = tuple(analysis.renamed(d) for d in analysis.diagnostics if not config.ignored(
        d.code, str(analysis.path_of(d.span)) if d.span else None))
    return Analysis(result.corpus, kept, real, files)


def _place(paths: tuple[Path, ...], buffers: Mapping[Path, str], prefix: Path,
           real: dict[str, Path]) -> list[Path]:
    """Copy the files (or write their buffers) as `prefix-NNNN-name`, in order."""
    out = []
    for i, p in enumerate(paths):
        read = prefix.parent / f"{prefix.name}{i:04d}-{p.name}"
        if p in buffers:
            read.write_text(buffers[p], encoding="utf-8")
        else:
            shutil.copyfile(p, read)
        real[display_path(read)] = p
        out.append(read)
    return out


def case_diagnostics(analysis: Analysis, path: Path, text: str) -> list[Diagnostic]:
    """The diagnostics of a .tests buffer, against the analysed corpus: those `golsc-rules
    test` stops on (syntax, unknown predicates, sorts and rules)."""
    from golsc_rules.ir.cases import load_cases

    corpus = analysis.corpus
    if corpus is None:
        return []
    with tempfile.TemporaryDirectory(prefix="golsc-rules-lsp-") as tmp:
        read = Path(tmp).resolve() / path.name
        read.write_text(text, encoding="utf-8")
        name = display_path(read)
        # every rule written, built or not: a typo in a rule is reported there, not here
        _, diags = load_cases([read], corpus.vocabulary, corpus.english,
                              {a.rule_id for a, _ in corpus.ast_rules})
    return [analysis.renamed(_moved(d, name, str(path))) for d in diags]


def _moved(d: Diagnostic, old: str, new: str) -> Diagnostic:
    """The diagnostic with spans in the temporary file renamed to the document's path."""
    from dataclasses import replace

    def fix(s: Span) -> Span:
        return replace(s, path=new) if s.path == old else s

    return replace(d, span=fix(d.span) if d.span else None,
                   related=tuple(fix(s) for s in d.related))
