"""Run the linter over a corpus: front-end diagnostics plus every corpus-level rule, then the
selection, the per-file ignores and the `# noqa` comments (golsc_rules/lint/noqa.py)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, GolscError, Severity
from golsc_rules.ir.corpus import Corpus, display_path, load_corpus
from golsc_rules.lint import noqa
from golsc_rules.lint.registry import ALWAYS_REPORTED, all_rules, selected
from golsc_rules.syntax.source import Source, read_source

IgnoredFn = Callable[[str, "str | None"], bool]  # (code, path) -> ignored there by the config


@dataclass(frozen=True)
class LintResult:
    corpus: Corpus
    diagnostics: tuple[Diagnostic, ...]
    suppressed: int = 0  # diagnostics hidden by `# noqa` comments

    @property
    def errors(self) -> int:
        return sum(d.severity == Severity.ERROR for d in self.diagnostics)

    @property
    def warnings(self) -> int:
        return sum(d.severity == Severity.WARNING for d in self.diagnostics)


def lint(paths: list[Path] | None = None, vocab: list[Path] | None = None,
         select: list[str] | None = None, ignore: list[str] | None = None,
         deep: bool = False, ignored_in: IgnoredFn | None = None) -> LintResult:
    """Load and check a corpus; the diagnostics are sorted by file, line, column and code.
    `ignored_in` is the configuration's per-file ignores."""
    corpus, found = load_corpus(paths, vocab)
    diags = list(found)
    rules = all_rules()
    for rule_cls in rules.values():
        if rule_cls.deep and not deep:
            continue
        diags.extend(rule_cls().check(corpus))

    def ran(code: str, path: str | None) -> bool:
        if code in ALWAYS_REPORTED:
            return True
        cls = rules.get(code)
        return selected(code, select or [], ignore or []) and (deep or cls is None or not cls.deep) \
            and not (ignored_in is not None and ignored_in(code, path))

    kept = [d for d in dict.fromkeys(diags) if ran(d.code, d.span.path if d.span else None)]
    directives = _directives(corpus, kept)
    shown, used = noqa.suppress(kept, directives)
    reported = {(d.span.path, d.span.line) for d in diags if d.span is not None}
    stale = [d for d in noqa.unused(directives, used, ran, reported)
             if ran(d.code, d.span.path if d.span else None)]
    return LintResult(corpus, tuple(sorted(shown + stale, key=Diagnostic.sort_key)),
                      len(kept) - len(shown))


def _directives(corpus: Corpus, diags: list[Diagnostic]) -> dict[str, dict[int, noqa.Directive]]:
    """The `# noqa` directives of the corpus's rule files and of its own vocabulary files;
    a file that could not be read or parsed has none (its comments cannot be judged)."""
    broken = {d.span.path for d in diags if d.code in ALWAYS_REPORTED and d.span}
    sources: list[Source | None] = [f.source for f in corpus.files if f.tree is not None]
    if not corpus.borrowed_vocabulary:
        sources.extend(_read(Path(p)) for p in corpus.vocabulary.files)
    out: dict[str, dict[int, noqa.Directive]] = {}
    for src in sources:
        if src is not None and src.path not in broken and "noqa" in src.text.lower():
            found = noqa.directives(src)
            if found:
                out[src.path] = found
    return out


def _read(path: Path) -> Source | None:
    try:
        return read_source(path, display_path(path))
    except GolscError:
        return None
