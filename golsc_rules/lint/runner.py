"""Run the linter over a corpus: front-end diagnostics plus every corpus-level rule."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, Severity
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.lint.registry import all_rules, selected


@dataclass(frozen=True)
class LintResult:
    corpus: Corpus
    diagnostics: tuple[Diagnostic, ...]

    @property
    def errors(self) -> int:
        return sum(d.severity == Severity.ERROR for d in self.diagnostics)

    @property
    def warnings(self) -> int:
        return sum(d.severity == Severity.WARNING for d in self.diagnostics)


def lint(paths: list[Path] | None = None, vocab: list[Path] | None = None,
         select: list[str] | None = None, ignore: list[str] | None = None,
         deep: bool = False) -> LintResult:
    """Load and check a corpus; the diagnostics are sorted by file, line, column and code."""
    corpus, diags = load_corpus(paths, vocab)
    for rule_cls in all_rules().values():
        if rule_cls.deep and not deep:
            continue
        diags.extend(rule_cls().check(corpus))
    kept = [d for d in diags if selected(d.code, select or [], ignore or [])]
    unique = list(dict.fromkeys(kept))
    return LintResult(corpus, tuple(sorted(unique, key=Diagnostic.sort_key)))
