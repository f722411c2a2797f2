"""Diagnostic renderers: text (with source line and caret), json, sarif and github, and the
`--statistics` table."""

from __future__ import annotations

import json
from collections import Counter
from collections.abc import Callable, Collection, Sequence

from golsc_rules import __version__
from golsc_rules.errors import Diagnostic
from golsc_rules.lint.registry import all_rules
from golsc_rules.syntax.source import Source

SourceLookup = Callable[[str], Source | None]


#: ANSI styles of the text output on a terminal (`render_text(colour=True)`)
_STYLE = {"error": "\x1b[1;31m", "warning": "\x1b[1;33m", "info": "\x1b[1;34m",
          "code": "\x1b[1m", "help": "\x1b[36m"}
_RESET = "\x1b[0m"


def _paint(text: str, style: str, colour: bool) -> str:
    return f"{_STYLE.get(style, '')}{text}{_RESET}" if colour and style in _STYLE else text


def render_text(diags: Sequence[Diagnostic], lookup: SourceLookup, colour: bool = False) -> str:
    """ruff-like: `path:line:col: CODE message`, the source line, a caret, a help line; with
    `colour`, the code, severity, caret and help in ANSI colours (for a terminal)."""
    blocks = []
    for d in diags:
        where = f"{d.span}: " if d.span else ""
        sev = d.severity.value
        lines = [f"{where}{_paint(d.code, 'code', colour)} {_paint(sev, sev, colour)}: "
                 f"{d.message}"]
        src = lookup(d.span.path) if d.span else None
        if src is not None and d.span is not None:
            text = src.line_text(d.span.line).expandtabs(1)
            if text.strip():
                width = max(1, (d.span.end_col - d.span.col) if d.span.end_line == d.span.line
                            else len(text) - d.span.col + 1)
                gutter = f"{d.span.line:>4} | "
                lines.append(gutter + text)
                lines.append(" " * (len(gutter) + d.span.col - 1)
                             + _paint("^" * min(width, 80), sev, colour))
        if d.help:
            lines.append(f"  {_paint('help', 'help', colour)}: {d.help}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def _span_dict(d: Diagnostic) -> dict[str, object] | None:
    if d.span is None:
        return None
    s = d.span
    return {"path": s.path, "line": s.line, "col": s.col, "end_line": s.end_line,
            "end_col": s.end_col}


def render_json(diags: Sequence[Diagnostic]) -> str:
    out = [{"code": d.code, "severity": d.severity.value, "message": d.message,
            "location": _span_dict(d), "help": d.help} for d in diags]
    return json.dumps(out, indent=2, ensure_ascii=False)


def render_github(diags: Sequence[Diagnostic]) -> str:
    """GitHub Actions workflow commands, one a line."""
    lines = []
    for d in diags:
        level = "error" if d.severity.value == "error" else "warning"
        loc = ""
        if d.span:
            loc = (f" file={d.span.path},line={d.span.line},col={d.span.col},"
                   f"endLine={d.span.end_line},endColumn={d.span.end_col},title={d.code}")
        msg = f"{d.code} {d.message}" + (f" (help: {d.help})" if d.help else "")
        lines.append(f"::{level}{loc}::{msg.replace(chr(10), ' ')}")
    return "\n".join(lines)


def render_sarif(diags: Sequence[Diagnostic]) -> str:
    """SARIF 2.1.0 with one reportingDescriptor per lint rule."""
    rules = [{"id": code, "name": cls.name, "shortDescription": {"text": cls.summary()},
              "defaultConfiguration": {"level": cls.severity.value}}
             for code, cls in all_rules().items()]
    results = []
    for d in diags:
        r: dict[str, object] = {"ruleId": d.code, "level": d.severity.value,
                                "message": {"text": d.message + (f" help: {d.help}" if d.help
                                                                 else "")}}
        if d.span:
            r["locations"] = [{"physicalLocation": {
                "artifactLocation": {"uri": d.span.path},
                "region": {"startLine": d.span.line, "startColumn": d.span.col,
                           "endLine": d.span.end_line, "endColumn": d.span.end_col}}}]
        results.append(r)
    doc = {"$schema": "https://json.schemastore.org/sarif-2.1.0.json", "version": "2.1.0",
           "runs": [{"tool": {"driver": {"name": "golsc-rules", "version": __version__,
                                         "rules": rules}}, "results": results}]}
    return json.dumps(doc, indent=2, ensure_ascii=False)


def statistics(diags: Sequence[Diagnostic], fixable: Collection[str] = ()
               ) -> list[tuple[str, str, int, bool]]:
    """(code, name, count, fixable) per code, the most frequent first, then by code."""
    counts = Counter(d.code for d in diags)
    rules = all_rules()
    rows = [(code, rules[code].name if code in rules else "", n, code in fixable)
            for code, n in counts.items()]
    return sorted(rows, key=lambda r: (-r[2], r[0]))


def render_statistics_text(rows: Sequence[tuple[str, str, int, bool]]) -> str:
    """ruff's `--statistics`: count, code, `[*]` when `--fix` can fix some of them, name."""
    width = max((len(str(n)) for _, _, n, _ in rows), default=1)
    return "\n".join(f"{n:>{width}}  {code}  {'[*]' if fix else '   '} {name}"
                     for code, name, n, fix in rows)


def render_statistics_json(rows: Sequence[tuple[str, str, int, bool]]) -> str:
    return json.dumps([{"code": code, "name": name, "count": n, "fixable": fix}
                       for code, name, n, fix in rows], indent=2)
