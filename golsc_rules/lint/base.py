"""The base class of lint rules; its docstring becomes the rule's reference page."""

from __future__ import annotations

from collections.abc import Iterable
from typing import ClassVar

from golsc_rules.errors import Diagnostic, Severity
from golsc_rules.ir.corpus import Corpus


class LintRule:
    """A lint rule with a stable code.

    Rules whose diagnostics come from parsing or building the IR (syntax errors, unknown
    predicates, sort mismatches ...) have no `check`: the front ends emit their code, and the
    class documents it and makes it selectable.
    """

    code: ClassVar[str]
    name: ClassVar[str]
    severity: ClassVar[Severity] = Severity.ERROR
    deep: ClassVar[bool] = False

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        return ()

    @classmethod
    def summary(cls) -> str:
        return (cls.__doc__ or "").strip().splitlines()[0]

    @classmethod
    def make(cls, message: str, span: object, help: str = "") -> Diagnostic:
        return Diagnostic(cls.code, cls.severity, message, span, help)  # type: ignore[arg-type]


class DeepLintRule(LintRule):
    """A `lint --deep` rule: its findings come from the Z3 checks of `golsc-rules prove`, run
    once per corpus for every deep code."""

    deep = True

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        from golsc_rules.logic.report import deep_diagnostics

        for message, span, help in deep_diagnostics(corpus, self.code):
            yield self.make(message, span, help)
