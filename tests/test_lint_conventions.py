"""The lint conventions a ruff user expects (issue 9): `# noqa` comments and R430 for a stale
one, --select/--ignore that never hide a syntax error, --exit-zero, --statistics, `fmt --diff`
and `lint --fix` for the certain renames. In-process: direct calls and typer's CliRunner."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import CLEAN_RULES, VOCAB_TEXT, CliResult, invoke, write_corpus
from golsc_rules.fmt import format_path
from golsc_rules.lint.noqa import directives
from golsc_rules.lint.runner import lint
from golsc_rules.syntax.source import Source

HEAD = 'rule {id} "A rule"\n  handbook "Right-of-way and intersections > Visibility"\n'
UNUSED_Y = "  fol forall x, y. Stopped(x) -> must Stop(x)"  # Q303 at y
TYPO = "  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOff(y, x) -> must Yield(x, y)"
TYPO_OWN = "  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOff(y, x) -> must Stop(x)"
SYNTAX_ERROR = 'rule TS-050 "Broken"\n  handbook "Right-of-way and intersections > Visibility"\n' \
               "  fol forall x. Stopped(x) -> must Stop(x\n"


def cli(*args: object) -> CliResult:
    return invoke("--isolated", *args)


def rule(n: int, fol: str) -> str:
    return HEAD.format(id=f"TS-{100 + n:03d}") + fol + "\n"


@pytest.fixture
def corpus(tmp_path: Path):
    """A corpus: the conftest's clean rules and vocabulary, and a.rules holding `rules`."""
    def make(*rules: str) -> Path:
        root = write_corpus(tmp_path / "c", {"a.rules": "".join(rules), "clean.rules": CLEAN_RULES})
        return root
    return make


def codes(root: Path, **kw) -> list[tuple[str, int]]:
    return [(d.code, d.span.line if d.span else 0) for d in lint([root], **kw).diagnostics
            if d.code not in ("V205", "V206")]


# ---- # noqa ---------------------------------------------------------------------------------
def test_noqa_with_a_code_suppresses_that_code_on_its_line_only(corpus):
    root = corpus(rule(1, UNUSED_Y + "  # noqa: Q303"), rule(2, UNUSED_Y.replace("Stopped",
                                                                                 "TurningLeft")))
    assert codes(root) == [("Q303", 6)]
    assert lint([root]).suppressed == 1


def test_noqa_names_several_codes_and_other_codes_stay(corpus):
    root = corpus(rule(1, "  fol forall x, y. Stoped(x) -> must Stop(x)  # NOQA:Q303,V203"))
    # V201 is not named: it stays; Q303 is not reported (the rule did not build), V203 neither:
    # both stale
    got = lint([root]).diagnostics
    assert [d.code for d in got if d.code not in ("V205", "V206")] == ["V201", "R430"]
    assert "no Q303, V203 on this line" in got[-1].message


def test_blanket_noqa_suppresses_every_code_on_its_line(corpus):
    root = corpus(rule(1, "  fol forall x, y. Stoped(x) & Vehicl(y) -> must Stop(x)  # noqa"))
    assert codes(root) == []


def test_a_noqa_that_suppresses_nothing_is_r430(corpus):
    root = corpus(rule(1, "  fol forall x. Stopped(x) -> must Stop(x)  # noqa: Q303"),
                  rule(2, "  fol forall x. TurningLeft(x) -> must Stop(x)  # why # noqa"),
                  rule(3, "  fol forall x. Stopped(x) -> may Proceed(x)  # noqa: Q999"),
                  rule(4, "  fol forall x. TurningLeft(x) -> may Proceed(x)  # noqa:"))
    got = [d for d in lint([root]).diagnostics if d.code == "R430"]
    text = (root / "rules" / "a.rules").read_text(encoding="utf-8").splitlines()
    assert [(d.span.line, d.span.col) for d in got] == \
        [(n, text[n - 1].index("# noqa") + 1) for n in (3, 6, 9, 12)]
    assert "unused blanket" in got[1].message and "unknown code" in got[2].message
    assert all(d.severity.value == "warning" and d.help for d in got)
    assert codes(root, ignore=["R430"]) == []


def test_r430_judges_only_the_codes_that_ran(corpus):
    root = corpus(rule(1, "  fol forall x. Stopped(x) -> must Stop(x)  # noqa: Z502, Q303"))
    assert codes(root, ignore=["Q303"]) == []  # Q303 ignored: not judged; Z502 needs --deep
    assert codes(root, select=["Q", "R"]) == [("R430", 3)]


def test_noqa_works_in_a_vocabulary_file(tmp_path: Path):
    unused = 'observable Parked(road_user)  # noqa: V206\n  reads "{1} is parked"\n' \
             '  means "not moving, left there"\n'
    root = write_corpus(tmp_path / "c", {"clean.rules": CLEAN_RULES}, VOCAB_TEXT + unused)
    assert lint([root]).diagnostics == ()
    bare = write_corpus(tmp_path / "d", {"clean.rules": CLEAN_RULES},
                        VOCAB_TEXT + unused.replace("  # noqa: V206", ""))
    assert [d.code for d in lint([bare]).diagnostics] == ["V206"]


def test_noqa_in_a_string_is_not_a_comment():
    src = Source.of("x.rules", 'rule TS-001 "a # noqa"\n  note "# noqa: Q303"  # noqa: V201\n')
    found = directives(src)
    assert list(found) == [2] and found[2].codes == ("V201",)


# ---- syntax errors are never hidden ---------------------------------------------------------
def test_select_and_ignore_never_hide_a_syntax_error(corpus):
    root = corpus(SYNTAX_ERROR)
    assert [c for c, _ in codes(root, select=["Q303"])] == ["E100"]
    assert [c for c, _ in codes(root, ignore=["E"])] == ["E100"]
    assert [c for c, _ in codes(root, ignored_in=lambda code, path: True)] == ["E100"]
    r = cli("lint", root, "--select", "V201")
    assert r.code == 1 and "E100 error" in r.stdout


def test_noqa_does_not_hide_a_syntax_error(corpus):
    root = corpus(SYNTAX_ERROR.replace("Stop(x\n", "Stop(x  # noqa\n"))
    assert [c for c, _ in codes(root)] == ["E100"]


# ---- --exit-zero and --statistics -----------------------------------------------------------
def test_exit_zero_keeps_the_findings_and_exits_0(corpus):
    root = corpus(rule(1, TYPO))
    assert cli("lint", root).code == 1
    r = cli("lint", root, "--exit-zero")
    assert r.code == 0 and "V201 error: unknown predicate 'InPathOff'" in r.stdout


def test_statistics_counts_per_code(corpus):
    root = corpus(rule(1, TYPO_OWN), rule(2, UNUSED_Y),
                  rule(3, UNUSED_Y.replace("y", "z").replace("Stopped", "TurningLeft")))
    r = cli("lint", root, "--statistics", "--select", "V201,Q303")
    assert r.code == 1, r.output
    lines = r.stdout.splitlines()
    assert lines[:2] == ["2  Q303      unused-variable", "1  V201  [*] unknown-predicate"]
    assert "unknown predicate" not in r.stdout  # the table instead of the findings
    assert lines[-1] == "6 rules in 2 files: 1 error, 2 warnings"
    rows = json.loads(cli("lint", root, "--statistics", "--format", "json",
                          "--select", "V201,Q303").stdout)
    assert rows == [{"code": "Q303", "name": "unused-variable", "count": 2, "fixable": False},
                    {"code": "V201", "name": "unknown-predicate", "count": 1, "fixable": True}]
    assert cli("lint", root, "--statistics", "--format", "sarif").code == 2


# ---- fmt --diff -----------------------------------------------------------------------------
MESSY = 'rule TS-001   "A rule"\n   handbook "Right-of-way and intersections > Visibility"\n' \
        " fol forall x. Stopped(x) -> must Stop(x)\n"


def test_fmt_diff_prints_a_patch_writes_nothing_and_exits_1(tmp_path: Path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.rules").write_text(MESSY, encoding="utf-8")
    r = cli("fmt", "--diff", "a.rules")
    assert r.code == 1, r.output
    assert (tmp_path / "a.rules").read_text(encoding="utf-8") == MESSY
    assert r.stdout.startswith("--- a.rules\n+++ a.rules\n@@ ")
    assert "-rule TS-001   \"A rule\"\n" in r.stdout and "+rule TS-001 \"A rule\"\n" in r.stdout
    assert "1 file would be reformatted" in r.stderr and "reformatted" not in r.stdout
    if shutil.which("patch") is None:
        return
    # the patch turns the file into what fmt writes
    subprocess.run(["patch", "-s", "-p0"], input=r.stdout, text=True, check=True, cwd=tmp_path)
    assert (tmp_path / "a.rules").read_text(encoding="utf-8") == \
        format_path(tmp_path / "a.rules", "a.rules").formatted
    again = cli("fmt", "--diff", "a.rules")
    assert again.code == 0 and again.stdout == ""


# ---- lint --fix -----------------------------------------------------------------------------
def test_fix_renames_a_predicate_with_one_close_name(corpus):
    root = corpus("# the file's own comment\n", rule(1, TYPO_OWN + "  # a trailing comment"))
    path = root / "rules" / "a.rules"
    before = path.read_text(encoding="utf-8")
    assert "1 finding fixable with `golsc-rules lint --fix`" in cli("lint", root).stdout
    r = cli("lint", root, "--fix")
    assert r.code == 0, r.output
    assert "fixed 1 finding" in r.stdout
    assert path.read_text(encoding="utf-8") == before.replace("InPathOff", "InPathOf")


def test_fix_leaves_a_name_with_several_close_names(corpus):
    # Stoped: Stopped and Stop are both close
    root = corpus(rule(1, "  fol forall x. Stoped(x) -> must Stop(x)"))
    before = (root / "rules" / "a.rules").read_text(encoding="utf-8")
    assert "fixable" not in cli("lint", root).stdout
    r = cli("lint", root, "--fix")
    assert r.code == 1 and "fixed" not in r.stdout
    assert (root / "rules" / "a.rules").read_text(encoding="utf-8") == before


def test_fix_is_refused_when_the_file_would_not_lint_with_fewer_errors(corpus):
    # Pedestrain -> Pedestrian makes x a vehicle and a pedestrian: still one error
    root = corpus(rule(1, "  fol forall x. Vehicle(x) & Pedestrain(x) -> must Stop(x)"))
    before = (root / "rules" / "a.rules").read_text(encoding="utf-8")
    r = cli("lint", root, "--fix")
    assert r.code == 1
    assert "not fixed (Pedestrain -> Pedestrian)" in r.stderr
    assert (root / "rules" / "a.rules").read_text(encoding="utf-8") == before


def test_fix_is_refused_when_the_fixed_rule_would_duplicate_another(corpus):
    # InPathOf makes TS-101 the same formula as clean.rules' TS-001 (R402, in the other file)
    root = corpus(rule(1, TYPO))
    r = cli("lint", root, "--fix")
    assert r.code == 1 and "not fixed (InPathOff -> InPathOf)" in r.stderr
    assert "InPathOff(" in (root / "rules" / "a.rules").read_text(encoding="utf-8")


def test_fix_touches_neither_ignored_nor_suppressed_findings(corpus):
    root = corpus(rule(1, TYPO_OWN),
                  rule(2, TYPO_OWN.replace("InPathOff", "InPathOfff") + "  # noqa"))
    before = (root / "rules" / "a.rules").read_text(encoding="utf-8")
    assert cli("lint", root, "--fix", "--ignore", "V201").code == 0
    assert (root / "rules" / "a.rules").read_text(encoding="utf-8") == before
    assert cli("lint", root, "--fix", "--select", "Q").code == 0
    assert (root / "rules" / "a.rules").read_text(encoding="utf-8") == before
    assert cli("lint", root, "--fix").code == 0
    after = (root / "rules" / "a.rules").read_text(encoding="utf-8")
    assert after.count("InPathOff(") == 0 and after.count("InPathOfff(") == 1
