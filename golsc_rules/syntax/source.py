"""Read a source file safely: size, encoding, binary content and nesting depth are checked first."""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from pathlib import Path

from golsc_rules.errors import GolscError, Span, error

MAX_BYTES = 2 * 1024 * 1024  # [bytes] larger files are refused, not parsed
MAX_DEPTH = 64  # [levels] of nested parentheses in one formula


@dataclass(frozen=True)
class Source:
    """The text of one file with a line index, so offsets map to line and column."""

    path: str
    text: str
    _starts: tuple[int, ...] = field(default=(), compare=False, repr=False)

    @staticmethod
    def of(path: str, text: str) -> Source:
        starts = [0]
        starts.extend(i + 1 for i, ch in enumerate(text) if ch == "\n")
        return Source(path, text, tuple(starts))

    def position(self, offset: int) -> tuple[int, int]:
        """1-based line and column of a character offset."""
        line = bisect.bisect_right(self._starts, offset) - 1
        return line + 1, offset - self._starts[line] + 1

    def span(self, start: int, end: int) -> Span:
        line, col = self.position(start)
        end_line, end_col = self.position(max(start, end))
        return Span(self.path, line, col, end_line, end_col, start, end)

    def line_text(self, line: int) -> str:
        if line < 1 or line > len(self._starts):
            return ""
        start = self._starts[line - 1]
        stop = self._starts[line] - 1 if line < len(self._starts) else len(self.text)
        return self.text[start:stop]


def read_source(path: Path, display: str | None = None) -> Source:
    """Read and check a file; a problem raises GolscError with a located diagnostic."""
    name = display or str(path)
    try:
        data = path.read_bytes()
    except IsADirectoryError:
        raise GolscError(error("E110", f"{name} is a folder, not a file", None,
                               "pass the folder itself to lint it whole")) from None
    except OSError as exc:
        raise GolscError(error("E110", f"cannot read {name}: {exc.strerror}", None,
                               "check the path and its permissions")) from None
    return decode_source(data, name)


def decode_source(data: bytes, name: str) -> Source:
    """Check raw bytes (size, NUL bytes, UTF-8) and return the decoded source."""
    whole = Span(name, 1, 1, 1, 1)
    if len(data) > MAX_BYTES:
        raise GolscError(error(
            "E105", f"file is too large: {len(data) / 2**20:.1f} MiB, the limit is "
            f"{MAX_BYTES / 2**20:.0f} MiB", whole, "split the rules over several files"))
    if b"\x00" in data:
        at = data.index(b"\x00")
        src = Source.of(name, data[:at].decode("utf-8", "replace"))
        raise GolscError(error("E102", "file is binary: it contains a NUL byte",
                               src.span(at, at), "rule and vocabulary files are UTF-8 text"))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        src = Source.of(name, data[: exc.start].decode("utf-8", "replace"))
        at = len(src.text)
        raise GolscError(error(
            "E101", f"file is not valid UTF-8: byte 0x{data[exc.start]:02x} at offset {exc.start}",
            src.span(at, at), "save the file as UTF-8")) from None
    if text.startswith("\ufeff"):
        text = text[1:]
    return Source.of(name, text)


def check_depth(src: Source, start: int = 0, end: int | None = None, strings: bool = True
                ) -> None:
    """Refuse formulas nested deeper than MAX_DEPTH, before any parser recurses into them."""
    depth = 0
    in_string = in_comment = False
    for i in range(start, len(src.text) if end is None else end):
        ch = src.text[i]
        if not strings and ch == '"':
            continue
        if in_comment:
            in_comment = ch != "\n"
        elif in_string:
            in_string = ch != '"'
        elif ch == "#":
            in_comment = True
        elif ch == '"':
            in_string = True
        elif ch == "(":
            depth += 1
            if depth > MAX_DEPTH:
                raise GolscError(error(
                    "E104", f"parentheses nested more than {MAX_DEPTH} deep", src.span(i, i + 1),
                    "flatten the formula: conjunctions and disjunctions take any number of operands"))
        elif ch == ")":
            depth = max(0, depth - 1)
