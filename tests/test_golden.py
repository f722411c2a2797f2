"""Golden tests: each tests/golden/*.rules file states, in its header, the diagnostics it must produce.

Header lines (comments before the first rule):

- `# expect: CODE LINE:COL`: a diagnostic in the file itself;
- `# expect: CODE PATH:LINE:COL`: a diagnostic in another file, PATH relative to tests/golden/;
- `# expect: none`: the file is clean;
- `# help: CODE TEXT`: some CODE diagnostic's help contains TEXT;
- `# ignore: CODE, CODE`: codes not reported for this file (passed to lint as --ignore).

The vocabulary is tests/golden/vocab/, the chapter list tests/golden/handbook-chapters.txt.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from conftest import GOLDEN, run_cli
from golsc_rules.lint.runner import lint

FILES = sorted(GOLDEN.glob("*.rules"))
_HEADER = re.compile(r"^#\s*(expect|help|ignore):\s*(.*?)\s*$")


@dataclass
class Header:
    expected: set[tuple[str, str, int, int]] = field(default_factory=set)
    clean: bool = False
    helps: list[tuple[str, str]] = field(default_factory=list)
    ignore: list[str] = field(default_factory=list)


def header(path: Path) -> Header:
    h = Header()
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        m = _HEADER.match(line)
        if not m:
            continue
        kind, value = m.groups()
        if kind == "expect" and value == "none":
            h.clean = True
        elif kind == "expect":
            code, where = value.split()
            parts = where.split(":")
            other = parts[0] if len(parts) == 3 else path.name
            h.expected.add((code, other, int(parts[-2]), int(parts[-1])))
        elif kind == "help":
            code, text = value.split(" ", 1)
            h.helps.append((code, text))
        else:
            h.ignore.extend(c.strip() for c in value.split(",") if c.strip())
    return h


def located(d, golden: Path) -> tuple[str, str, int, int]:
    assert d.span is not None, d
    where = Path(d.span.path).resolve()
    rel = where.relative_to(golden.resolve()).as_posix()
    return (d.code, rel, d.span.line, d.span.col)


def test_there_are_enough_golden_files():
    assert len(FILES) >= 12


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_golden(path: Path):
    h = header(path)
    assert h.clean != bool(h.expected), f"{path.name}: state `# expect:` lines or `# expect: none`"
    result = lint([path], vocab=[GOLDEN / "vocab"], ignore=h.ignore)
    got = {located(d, GOLDEN) for d in result.diagnostics}
    assert got == h.expected, "\n".join(f"{d.span}: {d.code} {d.message}"
                                        for d in result.diagnostics)
    for code, text in h.helps:
        helps = [d.help for d in result.diagnostics if d.code == code]
        assert any(text in x for x in helps), (code, text, helps)
    for d in result.diagnostics:
        assert d.message and d.help, d


def test_golden_files_are_self_contained():
    """The golden vocabulary and chapter list are clean on their own (no bundled corpus)."""
    result = lint([GOLDEN / "18-clean.rules"], vocab=[GOLDEN / "vocab"])
    assert result.diagnostics == ()
    assert set(result.corpus.chapters) == {"Right-of-way and intersections",
                                           "Pedestrians and crosswalks"}
    assert {p for p in result.corpus.vocabulary.predicates} >= {"InPathOf", "Yield", "Enter"}
    assert all("golden" in f for f in result.corpus.vocabulary.files)


def test_golden_through_the_cli():
    """One golden file through the installed command: same findings, as JSON."""
    import json

    path = GOLDEN / "05-sort-mismatch.rules"
    h = header(path)
    r = run_cli("lint", path, "--vocab", GOLDEN / "vocab", "--ignore", ",".join(h.ignore),
                "--format", "json")
    assert r.code == 1, r.output
    got = {(d["code"], Path(d["location"]["path"]).name, d["location"]["line"],
            d["location"]["col"]) for d in json.loads(r.stdout)}
    assert got == h.expected
