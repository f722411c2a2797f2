"""README.md opens with a two-command quick start; the second is the test command that CI runs."""

from __future__ import annotations

import re
import shlex

from conftest import REPO

README = (REPO / "README.md").read_text(encoding="utf-8")
CI = (REPO / ".ci" / "run").read_text(encoding="utf-8")


def blocks(lines: list[str]) -> list[list[str]]:
    """The fenced code blocks of some markdown lines, each as its non-empty lines."""
    out, current = [], None
    for line in lines:
        if line.startswith("```"):
            if current is None:
                current = []
            else:
                out.append(current)
                current = None
        elif current is not None and line.strip():
            current.append(line.strip())
    return out


def quick_start() -> list[str]:
    lines = README.splitlines()
    assert lines[0].startswith("# "), "the README starts with its title"
    headings = [i for i, line in enumerate(lines) if line.startswith("## ")]
    assert headings, "the README has sections"
    first = headings[0]
    intro = [line for line in lines[1:first] if line.strip()]
    assert intro and not any(line.startswith(("#", "```")) for line in intro), \
        "a paragraph between the title and the first section"
    assert lines[first] == "## Quick start"
    end = headings[1] if len(headings) > 1 else len(lines)
    (commands,) = blocks(lines[first + 1:end])
    return commands


def normalize(command: str) -> list[str]:
    """`python3 -m pytest -q` and `python -m pytest -q` are the same command in the CI venv."""
    words = shlex.split(command)
    if words and re.fullmatch(r"python3?(\.\d+)?", words[0]):
        words[0] = "python"
    return words


def test_quick_start_has_exactly_two_commands():
    commands = quick_start()
    assert len(commands) == 2, commands
    assert "golsc-rules lint" in commands[0] and "pip install" in commands[0]


def test_the_second_command_is_the_ci_test_command():
    commands = quick_start()
    ci = [line.strip() for line in CI.splitlines()
          if "pytest" in line and not line.strip().startswith("#")]
    assert len(ci) == 1, ci
    assert normalize(commands[1]) == normalize(ci[0])
    assert normalize(commands[1])[:3] == ["python", "-m", "pytest"]


def test_the_ci_script_installs_the_test_and_simulator_extras():
    """The replay tests run in the default test run: CI and README install what they need."""
    assert "'.[test,sim]'" in CI
    assert "'.[test,sim]'" in quick_start()[0]


def test_relative_links_in_readme_and_docs_resolve():
    """Every [text](path) link between our markdown files points at a file that exists."""
    link = re.compile(r"\]\(([^)#\s]+)(#[^)]*)?\)")
    files = [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]
    broken = []
    for md in files:
        for target, _ in link.findall(md.read_text(encoding="utf-8")):
            if "://" in target:
                continue
            if not (md.parent / target).exists():
                broken.append(f"{md.relative_to(REPO)} -> {target}")
    assert not broken, broken
