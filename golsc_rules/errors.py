"""Source spans, diagnostics and the one exception root of golsc-rules."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum


@dataclass(frozen=True, order=True)
class Span:
    """A region of a source file: 1-based lines and columns, 0-based character offsets."""

    path: str
    line: int
    col: int
    end_line: int
    end_col: int
    start: int = 0
    end: int = 0

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.col}"


class Severity(str, Enum):
    """How bad a diagnostic is; errors make a corpus unusable, warnings do not."""

    ERROR = "error"
    WARNING = "warning"


@dataclass(frozen=True)
class Diagnostic:
    """One finding: a stable code, where, what is wrong and how to fix it."""

    code: str
    severity: Severity
    message: str
    span: Span | None
    help: str = ""
    related: tuple[Span, ...] = field(default=())

    def sort_key(self) -> tuple[str, int, int, str]:
        if self.span is None:
            return ("", 0, 0, self.code)
        return (self.span.path, self.span.line, self.span.col, self.code)


class GolscError(Exception):
    """Root of every error golsc-rules raises on purpose; carries its diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic) -> None:
        if isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics = list(diagnostics)
        super().__init__("; ".join(d.message for d in self.diagnostics))


class UsageError(GolscError):
    """The user asked for something that cannot be done (bad option, missing file)."""


def error(code: str, message: str, span: Span | None, help: str = "") -> Diagnostic:
    """Build an error diagnostic."""
    return Diagnostic(code, Severity.ERROR, message, span, help)


def warning(code: str, message: str, span: Span | None, help: str = "") -> Diagnostic:
    """Build a warning diagnostic."""
    return Diagnostic(code, Severity.WARNING, message, span, help)
