"""Docs that run: every ```console block in README.md and docs/*.md is executed.

In a console block, a line `$ golsc-rules ...` is a command run from the repository's top
folder; the lines after it (up to the next `$` line) must appear in its output in that order,
and a line `[exit N]` gives its exit code (0 when absent).
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from conftest import REPO

EXIT = re.compile(r"^\[exit (\d+)\]$")


@dataclass(frozen=True)
class Example:
    path: str
    line: int
    command: str
    expected: tuple[str, ...]
    code: int


def _examples(path: Path) -> list[Example]:
    out: list[Example] = []
    lines = path.read_text(encoding="utf-8").splitlines()
    inside, current = False, None
    for number, line in enumerate(lines, 1):
        if line.startswith("```"):
            if current is not None:
                out.append(current)
                current = None
            inside = line.strip() == "```console" and not inside
            continue
        if not inside:
            continue
        if line.startswith("$ "):
            if current is not None:
                out.append(current)
            current = Example(str(path.relative_to(REPO)), number, line[2:], (), 0)
        elif current is not None and (m := EXIT.match(line.strip())):
            current = Example(current.path, current.line, current.command, current.expected,
                              int(m.group(1)))
        elif current is not None and line.strip():
            current = Example(current.path, current.line, current.command,
                              (*current.expected, line.rstrip()), current.code)
    return out


DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
EXAMPLES = [e for p in DOCS for e in _examples(p)]


def test_the_docs_have_examples():
    assert len(EXAMPLES) >= 8
    assert {e.path for e in EXAMPLES} >= {"docs/cli.md"}


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda e: f"{e.path}:{e.line}")
def test_doc_example_runs(example: Example):
    words = shlex.split(example.command)
    assert words[0] == "golsc-rules", f"{example.path}:{example.line}: run golsc-rules commands"
    r = subprocess.run([sys.executable, "-m", "golsc_rules", *words[1:]], cwd=REPO,
                       capture_output=True, text=True, timeout=300)
    output = (r.stdout + r.stderr).splitlines()
    assert "Traceback" not in r.stderr, r.stderr
    assert r.returncode == example.code, f"{example.path}:{example.line}: exit {r.returncode}\n" \
        + r.stdout + r.stderr
    at = 0
    for want in example.expected:
        found = next((i for i in range(at, len(output)) if output[i].rstrip() == want), None)
        assert found is not None, (f"{example.path}:{example.line}: missing (in order) {want!r}"
                                   f"\n--- output:\n{r.stdout}{r.stderr}")
        at = found + 1
