"""Format rule files: canonical layout, verified to parse back to the same rules, written
atomically, or shown as a unified diff."""

from __future__ import annotations

import difflib
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import GolscError, error
from golsc_rules.render.layout import format_file
from golsc_rules.syntax import ast
from golsc_rules.syntax.fol import parse_rules_file
from golsc_rules.syntax.source import Source, read_source


@dataclass(frozen=True)
class FormatResult:
    path: Path
    original: str
    formatted: str

    @property
    def changed(self) -> bool:
        return self.original != self.formatted


def _same(a: ast.AFile, b: ast.AFile) -> bool:
    """Same rules (every field, formulas as trees), the same priority declarations and the
    same comments (as a multiset: putting the fields in canonical order moves the trailing
    comments with them)."""
    if sorted(c.text for c in a.comments) != sorted(c.text for c in b.comments) \
            or len(a.rules) != len(b.rules):
        return False
    if [(p.groups, p.note.value if p.note else None) for p in a.priorities] != \
            [(p.groups, p.note.value if p.note else None) for p in b.priorities]:
        return False
    for x, y in zip(a.rules, b.rules):
        plain = ("rule_id", "fol")
        if any(getattr(x, k) != getattr(y, k) for k in plain):
            return False
        for k in ("title", "handbook", "statutes", "sources", "notes"):
            vx, vy = getattr(x, k), getattr(y, k)
            vals = (lambda v: [s.value for s in (v if isinstance(v, tuple) else (v,))])
            if vals(vx) != vals(vy):
                return False
        if [s.value.split() for s in x.english] != [s.value.split() for s in y.english]:
            return False
    return True


def format_source(src: Source) -> str:
    """The formatted text of a parsed source; raises if the result would not mean the same."""
    tree = parse_rules_file(src)
    text = format_file(tree, src.text)
    again = parse_rules_file(Source.of(src.path, text))
    if not _same(tree, again):
        raise GolscError(error("F001", "formatting would change what the file says; it was left "
                               "as it is", src.span(0, 0),
                               "please report this as a bug, with the file"))
    return text


def format_path(path: Path, display: str) -> FormatResult:
    src = read_source(path, display)
    return FormatResult(path, src.text, format_source(src))


def unified_diff(res: FormatResult, name: str) -> str:
    """What formatting would change, as a unified diff with `name` on both sides (`patch -p0`
    applies it); empty when nothing would."""
    before = res.original.splitlines(keepends=True)
    after = res.formatted.splitlines(keepends=True)
    lines = list(difflib.unified_diff(before, after, fromfile=name, tofile=name))
    return "".join(line if line.endswith("\n") else line + "\n\\ No newline at end of file\n"
                   for line in lines)


def write_atomically(path: Path, text: str) -> None:
    """Replace the file in one step: a crash leaves either the old or the new file."""
    mode = path.stat().st_mode
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            fh.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
