"""`# noqa` comments, as ruff reads them: which diagnostics a comment on their line suppresses,
and the directives (or codes in them) that suppressed nothing (R430)."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass

from golsc_rules.errors import Diagnostic, Span, warning
from golsc_rules.lint.registry import ALWAYS_REPORTED, all_rules
from golsc_rules.syntax.fol import collect_comments
from golsc_rules.syntax.source import Source

# `# noqa`, `# noqa: Q303`, `# NOQA:Q303,V201`, `# noqa: Q303 V201`; anywhere in a comment.
_DIRECTIVE = re.compile(r"#\s*noqa(?![\w-])(?P<colon>\s*:\s*(?P<codes>[A-Za-z]+[0-9]+"
                        r"(?:[\s,]+[A-Za-z]+[0-9]+)*)?)?", re.IGNORECASE)

RanFn = Callable[[str, str], bool]  # (code, path) -> did that check run on that file


@dataclass(frozen=True)
class Directive:
    """One `# noqa` comment: the codes it names, or None for a blanket `# noqa` (every code
    on its line); `malformed` for `# noqa:` followed by no code."""

    span: Span
    codes: tuple[str, ...] | None
    malformed: bool = False

    def covers(self, code: str) -> bool:
        return not self.malformed and (self.codes is None or code in self.codes)


def directives(src: Source) -> dict[int, Directive]:
    """Line -> its `# noqa` directive, for every comment of a file that holds one."""
    out: dict[int, Directive] = {}
    for comment in collect_comments(src):
        m = _DIRECTIVE.search(comment.text)
        if m is None:
            continue
        start = comment.span.start + m.start()
        span = src.span(start, comment.span.start + m.end())
        if m.group("colon") is None:
            out[span.line] = Directive(span, None)
        elif m.group("codes") is None:
            out[span.line] = Directive(span, (), malformed=True)
        else:
            codes = tuple(dict.fromkeys(c.upper() for c in re.split(r"[\s,]+", m.group("codes"))))
            out[span.line] = Directive(span, codes)
    return out


def suppress(diags: Sequence[Diagnostic], found: Mapping[str, dict[int, Directive]]
             ) -> tuple[list[Diagnostic], set[tuple[str, int, str]]]:
    """The diagnostics left once `# noqa` comments are applied, and the (path, line, code)
    uses of the directives. A diagnostic is suppressed by the directive on the line it is
    reported at (`path:LINE:col`); the codes of ALWAYS_REPORTED never are."""
    kept: list[Diagnostic] = []
    used: set[tuple[str, int, str]] = set()
    for d in diags:
        directive = found.get(d.span.path, {}).get(d.span.line) if d.span else None
        if d.span is None or directive is None or d.code in ALWAYS_REPORTED \
                or not directive.covers(d.code):
            kept.append(d)
            continue
        used.add((d.span.path, d.span.line, d.code))
    return kept, used


def unused(found: Mapping[str, dict[int, Directive]], used: set[tuple[str, int, str]],
           ran: RanFn, reported: set[tuple[str, int]]) -> list[Diagnostic]:
    """R430 for each directive, or code of one, that suppressed nothing. A code is judged only
    where its check ran (selected, `--deep` for Z codes, not ignored for the file): a
    `# noqa: Z502` is not stale in a run without `--deep`. A blanket `# noqa` is stale when no
    check of the run, selected or not, reported anything on its line (`reported`)."""
    known = all_rules()
    out: list[Diagnostic] = []
    for path, lines in found.items():
        for line, directive in lines.items():
            here = {code for p, n, code in used if p == path and n == line}
            out.extend(_judge(directive, here, known, lambda c: ran(c, path),
                              (path, line) in reported))
    return out


def _judge(directive: Directive, here: set[str], known: Iterable[str],
           ran: Callable[[str], bool], reported: bool) -> list[Diagnostic]:
    if directive.malformed:
        return [_r430("`# noqa:` names no code, so it suppresses nothing", directive.span,
                      "name the codes (`# noqa: Q303`), or write `# noqa` for every code")]
    if directive.codes is None:
        return [] if here or reported else [_r430("unused blanket `# noqa`: nothing on this line to "
                                      "suppress", directive.span, "remove the comment")]
    unknown = [c for c in directive.codes if c not in known]
    stale = [c for c in directive.codes if c in known and c not in here and ran(c)]
    out = []
    if unknown:
        out.append(_r430(f"unknown code in `# noqa`: {', '.join(unknown)}", directive.span,
                         "`golsc-rules rules` lists the codes"))
    if stale:
        out.append(_r430(f"unused `# noqa`: no {', '.join(stale)} on this line",
                         directive.span, f"remove {', '.join(stale)} from the comment"
                         + (" (or the comment)" if len(stale) == len(directive.codes) else "")))
    return out


def _r430(message: str, span: Span, help: str) -> Diagnostic:
    return warning("R430", message, span, help)
