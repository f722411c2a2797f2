"""Rough edges of issue 9, second round: recovery after a syntax error, hints in the file's own
syntax, rule ids found case-insensitively. In-process (typer's runner or direct calls)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from conftest import CLEAN_RULES, invoke, write_corpus
from golsc_rules.cli.main import app
from golsc_rules.errors import GolscError
from golsc_rules.syntax.fol import parse_rules_file, parse_rules_file_recovering
from golsc_rules.syntax.source import Source

HEAD = '  handbook "Right-of-way and intersections > X"\n'
BROKEN_THEN_TYPO = (
    'rule TS-101 "broken"\n' + HEAD + '  fol forall x. Vehicle(x) & -> must Stop(x)\n'
    'rule TS-102 "typo"\n' + HEAD + '  fol forall x. Vehicle(x) & Stoped(x) -> must Stop(x)\n')


def cli(*args: object) -> tuple[int, str]:
    result = invoke(*args)
    return result.code, result.output


# ---- 1. one syntax error no longer hides the rest of the file --------------------------------
def test_syntax_error_does_not_hide_a_later_rules_diagnostics(tmp_path: Path) -> None:
    root = write_corpus(tmp_path / "c", {"clean.rules": CLEAN_RULES, "bad.rules": BROKEN_THEN_TYPO})
    code, out = cli("lint", root / "rules", "--vocab", root / "vocab")
    assert code == 1
    assert "bad.rules:3:30: E100" in out  # the first error, located as before
    assert "unknown predicate 'Stoped'" in out  # the rule after it is still checked
    assert "bad.rules:6:" in out


def test_recovery_keeps_the_first_error_and_every_block_that_parses() -> None:
    text = ('rule AA-001 "a"\n  fol Foo(x) ->\n'
            'rule AA-002 "b"\n  fol forall x. Bar(x) -> must Baz(x)\n'
            'rule AA-003 "c"\n  fol ((\n'
            'priority AA-002 > AA-004\n'
            'rule AA-004 "d"\n  fol forall x. Bar(x) -> may not Baz(x)\n'
            'rule AA-005 "e"\n  fol forall x. Bar(x) -> must Baz(x)\n')
    src = Source.of("t.rules", text)
    tree, diags = parse_rules_file_recovering(src)
    with pytest.raises(GolscError) as strict:
        parse_rules_file(src)
    assert diags[0] == strict.value.diagnostics[0]  # same code, span and message as today
    # an unfinished block is reported where the next block starts, then parsing resumes there
    assert [(d.code, d.span.line if d.span else 0) for d in diags] == \
        [("E100", 3), ("E100", 7), ("E100", 9)]
    assert [r.rule_id for r in tree.rules] == ["AA-002", "AA-005"]
    assert len(tree.priorities) == 1


def test_recovery_on_a_clean_file_is_the_plain_parse() -> None:
    src = Source.of("clean.rules", CLEAN_RULES)
    tree, diags = parse_rules_file_recovering(src)
    assert diags == [] and tree == parse_rules_file(src)


# ---- 2. an unknown sort does not cascade; hints in the file's own syntax ---------------------
BAD_SORT_CASE = (
    'test TS-001-pos "an entity of an unknown sort, a fact about an undeclared one"\n'
    '  entities v1: vehicel, v2: pedestrian\n'
    '  facts InPathOf(v2, v1), Stopped(p2)\n'
    '  expect MustYield(v1, v2) by TS-001\n')


def test_unknown_sort_in_a_tests_file_is_reported_once_with_a_tests_hint(tmp_path: Path) -> None:
    root = write_corpus(tmp_path / "c")
    path = tmp_path / "bad.tests"
    path.write_text(BAD_SORT_CASE, encoding="utf-8")
    code, out = cli("test", path, "--rules", root / "rules", "--vocab", root / "vocab")
    assert code == 2
    assert "E133 error: unknown sort 'vehicel' for entity 'v1'" in out
    assert "unknown entity 'v1'" not in out  # no cascade about the entity declared above
    assert "unknown entity 'p2'" in out
    assert "help: declare it under `entities`, e.g. `p2: road_user`" in out
    assert '"entities"' not in out  # no JSON hint for a .tests file


def test_unknown_sort_in_a_scene_does_not_cascade(tmp_path: Path) -> None:
    scene = tmp_path / "s.json"
    scene.write_text('{"entities": {"v1": "vehicel"}, "facts": ["Stopped(v1)", "Stopped(p2)"]}',
                     encoding="utf-8")
    root = write_corpus(tmp_path / "c")
    code, out = cli("closure", "--facts", scene, "--rules", root / "rules", "--vocab",
                    root / "vocab")
    assert code == 2
    assert "unknown sort 'vehicel'" in out and "unknown entity 'v1'" not in out
    assert 'help: declare it in "entities", e.g. "p2": "road_user"' in out


# ---- 3. rules not in the default corpus; ids found case-insensitively ------------------------
DISAGREE = (
    'rule ZZ-010 "the two forms disagree"\n'
    '  handbook "Right-of-way and intersections > Uncontrolled intersection"\n'
    '  fol forall x, y. Vehicle(x) & InsideIntersection(y) -> must Yield(x, y)\n'
    '  english "If x is a vehicle and y is inside the intersection and x is a rail vehicle, '
    'then x must yield to y."\n')


def test_show_finds_a_rule_id_in_any_case() -> None:
    code, out = cli("show", "rw-008")
    assert code == 0 and out.startswith("RW-008  ")


def test_show_of_an_unknown_rule_tells_about_extend_rules() -> None:
    code, out = cli("show", "ZZ-404")
    assert code == 2
    assert "error: no rule ZZ-404" in out
    assert "--extend-rules FILE" in out and "--rules FILE" in out


def test_r406_help_names_extend_rules_and_show_then_renders_the_rule(tmp_path: Path) -> None:
    path = tmp_path / "new.rules"
    path.write_text(DISAGREE, encoding="utf-8")
    code, out = cli("lint", path)
    assert code == 1 and "R406" in out
    assert f"--extend-rules {path}" in out
    # `show` reads a rule with R406 (here with --rules: the bundled corpus costs a second)
    code, out = cli("show", "zz-010", "--as", "english", "--rules", path)
    assert code == 0, out
    assert "If x is a vehicle and y is inside the intersection, then x must yield to y." in out


def test_test_of_a_case_naming_an_unknown_rule_tells_about_extend_rules(tmp_path: Path) -> None:
    root = write_corpus(tmp_path / "c")
    path = tmp_path / "own.tests"
    path.write_text('test ZZ-010-pos "a rule of ones own"\n  entities v1: vehicle, v2: pedestrian\n'
                    '  facts InPathOf(v2, v1)\n  expect MustYield(v1, v2) by ZZ-010\n',
                    encoding="utf-8")
    code, out = cli("test", path, "--rules", root / "rules", "--vocab", root / "vocab")
    assert code == 2
    assert "E141" in out and "no rule ZZ-010" in out and "--extend-rules FILE" in out


# ---- 4. scenes in English and on standard input; `facts --as json` writes a scene ------------
ENGLISH_SCENE = "v1 is a vehicle. p1 is a pedestrian.\np1 is in the path of v1.\n"


def _small(tmp_path: Path) -> list[object]:
    root = write_corpus(tmp_path / "c")
    return ["--rules", root / "rules", "--vocab", root / "vocab"]


def test_closure_reads_an_english_scene_file(tmp_path: Path) -> None:
    scene = tmp_path / "scene.txt"
    scene.write_text(ENGLISH_SCENE, encoding="utf-8")
    code, out = cli("closure", "--facts", scene, *_small(tmp_path))
    assert code == 0, out
    assert "MustYield(v1, p1)\n  by TS-001: Vehicle(v1), Pedestrian(p1), InPathOf(p1, v1)" in out


def test_closure_reads_a_scene_on_standard_input(tmp_path: Path) -> None:
    result = CliRunner().invoke(app, ["closure", "--facts", "-",
                                      *map(str, _small(tmp_path))], input=ENGLISH_SCENE)
    assert result.exit_code == 0, result.output
    assert "MustYield(v1, p1)" in result.stdout


def test_an_english_scene_names_an_undeclared_entity_in_english(tmp_path: Path) -> None:
    scene = tmp_path / "scene.txt"
    scene.write_text("v1 is a vehicle. p2 is in the path of v1.\n", encoding="utf-8")
    code, out = cli("closure", "--facts", scene, *_small(tmp_path))
    assert code == 2
    assert "scene.txt:1:18: E136 error: unknown entity 'p2'" in out
    assert "help: say what it is, e.g. `p2 is a road user.`" in out


def test_facts_as_json_writes_a_scene_that_closure_accepts(tmp_path: Path) -> None:
    text = tmp_path / "scene.txt"
    text.write_text(ENGLISH_SCENE, encoding="utf-8")
    small = _small(tmp_path)
    code, out = cli("facts", text, "--as", "json", *small[2:])
    assert code == 0, out
    assert json.loads(out) == {"entities": {"v1": "vehicle", "p1": "pedestrian"},
                               "facts": ["InPathOf(p1, v1)"]}
    scene = tmp_path / "scene.json"
    scene.write_text(out, encoding="utf-8")
    code, out = cli("closure", "--facts", scene, *small)
    assert code == 0 and "MustYield(v1, p1)" in out


# ---- 5. test: -q, -k, -x, --lf, coverage of the selected files, --junit checked first ---------
SUITE = (
    'test TS-001-pos "yields to the pedestrian in its path"\n'
    '  entities v1: vehicle, p1: pedestrian\n  facts InPathOf(p1, v1)\n'
    '  expect MustYield(v1, p1) by TS-001\n\n'
    'test TS-001-planted "planted failure: nobody is in the path"\n'
    '  entities v1: vehicle, p1: pedestrian\n  facts CanSee(v1, p1)\n'
    '  expect MustYield(v1, p1)\n\n'
    'test TS-002-pos "stops when it cannot see a crossing road user"\n'
    '  entities v1: vehicle, p1: pedestrian\n  facts PathsCross(v1, p1), ~CanSee(v1, p1)\n'
    '  expect MustStop(v1) by TS-002\n')


@pytest.fixture
def suite(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> list[object]:
    """A small corpus (rules/clean.rules, rules/other.rules) and tests/clean.tests; a cache
    folder of its own."""
    monkeypatch.setenv("GOLSC_RULES_CACHE_DIR", str(tmp_path / "cache"))
    other = ('rule TS-010 "another file\'s rule"\n'
             '  handbook "Right-of-way and intersections > X"\n'
             '  fol forall x. Stopped(x) -> should Proceed(x)\n')
    root = write_corpus(tmp_path / "c", {"clean.rules": CLEAN_RULES, "other.rules": other})
    (root / "tests").mkdir()
    (root / "tests" / "clean.tests").write_text(SUITE, encoding="utf-8")
    return [root / "tests" / "clean.tests", "--rules", root / "rules", "--vocab", root / "vocab"]


def test_test_quiet_shows_only_failures_and_the_summary_last(suite: list[object]) -> None:
    code, out = cli("test", *suite, "-q")
    assert code == 1
    lines = out.strip().splitlines()
    assert lines[0].startswith("FAIL TS-001-planted")
    assert not any(x.startswith("PASS") for x in lines)
    # coverage counts the rules of clean.rules, the file of the tests run, not other.rules
    assert lines[-2:] == ["coverage: 2 of 4 rules exercised", "2 passed, 1 failed"]


def test_test_k_x_and_lf_select_cases(suite: list[object]) -> None:
    code, out = cli("test", *suite, "-k", "ts-002")
    assert code == 0 and out.strip().splitlines()[-1] == "1 passed, 0 failed"
    assert "TS-001" not in out.split("coverage:")[0]
    code, out = cli("test", *suite, "-x")
    assert code == 1
    assert "1 not run: stopped at the first failure (-x)" in out and "TS-002-pos" not in out
    assert out.strip().splitlines()[-1] == "1 passed, 1 failed"
    code, out = cli("test", *suite, "--lf")  # the planted case failed last time: only it runs
    assert code == 1 and out.strip().splitlines()[-1] == "0 passed, 1 failed"
    assert "TS-001-pos" not in out


def test_test_bad_junit_path_fails_before_the_run(suite: list[object], tmp_path: Path) -> None:
    code, out = cli("test", *suite, "--junit", tmp_path / "no" / "such" / "r.xml")
    assert code == 2
    assert "E110" in out and "cannot write the JUnit file" in out
    assert "passed" not in out  # nothing ran


# ---- 6. fmt keeps a trailing comment on its line, so a trailing `# noqa` survives ------------
def test_fmt_keeps_a_trailing_noqa_on_its_line_and_it_still_suppresses(tmp_path: Path) -> None:
    from golsc_rules.fmt import format_source

    text = ('rule TS-001 "t"   # why this rule\n'
            '  handbook "Right-of-way and intersections > Visibility"\n'
            '  fol forall x, y. Stopped(x)\n'
            '        -> must Stop(x)   # noqa: Q303\n')
    out = format_source(Source.of("t.rules", text))
    assert out == ('rule TS-001 "t"  # why this rule\n'
                   '  handbook "Right-of-way and intersections > Visibility"\n'
                   '  fol forall x, y. Stopped(x) -> must Stop(x)  # noqa: Q303\n')
    assert format_source(Source.of("t.rules", out)) == out
    root = write_corpus(tmp_path / "c", {"clean.rules": CLEAN_RULES, "t.rules": out})
    code, lint_out = cli("lint", root / "rules", "--vocab", root / "vocab", "--select", "Q,R430")
    assert code == 0, lint_out  # Q303 (y unused) is suppressed, the noqa is not stale


def test_fmt_keeps_comment_order_when_trailing_comments_cannot_stay() -> None:
    from golsc_rules.fmt import format_source

    # two comments on a formula that becomes one line: on lines of their own, in order
    text = ('rule TS-001 "t"\n  handbook "Right-of-way and intersections > Visibility"\n'
            '  fol forall x. Stopped(x)   # one\n      -> must Stop(x)  # two\n')
    out = format_source(Source.of("t.rules", text))
    assert out == ('rule TS-001 "t"\n  # one\n  # two\n'
                   '  handbook "Right-of-way and intersections > Visibility"\n'
                   '  fol forall x. Stopped(x) -> must Stop(x)\n')
    assert format_source(Source.of("t.rules", out)) == out


# ---- 7. list/rules --format json, rules CODE, -V, help without placeholders, export --to ------
def test_rules_code_prints_the_codes_documentation() -> None:
    from golsc_rules.lint.registry import all_rules
    from golsc_rules.reference import lint_page

    code, out = cli("rules", "q303")
    assert code == 0
    assert out.startswith("# Q303 unused-variable\n") and "## Fix" in out
    assert out.strip() in lint_page(all_rules()["Q303"])  # the text of docs/lint/Q303.md
    code, out = cli("rules", "Q330")
    assert code == 2 and "no lint code Q330; did you mean" in out


def test_rules_and_list_format_json() -> None:
    code, out = cli("rules", "--format", "json")
    assert code == 0
    rows = json.loads(out)
    q303 = next(r for r in rows if r["code"] == "Q303")
    assert q303 == {"code": "Q303", "name": "unused-variable", "severity": "warning",
                    "summary": "A variable of the `forall` prefix is never used.", "deep": False}
    code, out = cli("list", "--section", "Roundabouts > Entry", "--format", "json")
    assert code == 0
    [rb] = json.loads(out)
    assert rb["id"] == "RB-002" and rb["modality"] == ["must"] and rb["line"] >= 1
    assert rb["path"].endswith("11-roundabouts.rules")


def test_short_version_flag() -> None:
    from golsc_rules import __version__

    code, out = cli("-V")
    assert code == 0 and out.strip() == f"golsc-rules {__version__}"


def test_help_shows_no_python_type_placeholders_for_options() -> None:
    import re

    for command in ("lint", "test", "fmt", "show", "closure"):
        code, out = cli(command, "--help")
        assert code == 0
        options = out.split("Options")[1]
        # no Python types such as <list[Path]>; <bool> only on typer's own --help line
        assert not [x for x in re.findall(r"<[^>]+>", options) if "[" in x], command
        flags = [line for line in options.splitlines() if "<bool>" in line]
        assert all("--help" in line for line in flags), (command, flags)


def test_export_to_lists_its_choices() -> None:
    from golsc_rules.cli.closure_cmd import EXPORT_FORMATS
    from golsc_rules.export import EXPORTERS

    assert EXPORT_FORMATS == tuple(sorted(EXPORTERS))
    code, out = cli("export", "--help")
    assert code == 0 and "asp|smtlib|tptp" in out


# ---- colour on a terminal only ----------------------------------------------------------------
def test_diagnostics_are_coloured_on_a_terminal_only(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from golsc_rules.cli.common import use_colour
    from golsc_rules.errors import error
    from golsc_rules.lint.render import render_text

    class Tty:
        def isatty(self) -> bool:
            return True

    class Pipe:
        def isatty(self) -> bool:
            return False

    monkeypatch.delenv("NO_COLOR", raising=False)
    monkeypatch.delenv("FORCE_COLOR", raising=False)
    assert use_colour(Tty()) and not use_colour(Pipe())
    monkeypatch.setenv("NO_COLOR", "1")
    assert not use_colour(Tty())
    monkeypatch.delenv("NO_COLOR")
    monkeypatch.setenv("FORCE_COLOR", "1")
    assert use_colour(Pipe())
    d = error("V201", "unknown predicate 'Stoped'", None, "did you mean 'Stopped'?")
    plain, painted = render_text([d], lambda p: None), render_text([d], lambda p: None, True)
    assert "\x1b[" not in plain and plain == "V201 error: unknown predicate 'Stoped'\n" \
        "  help: did you mean 'Stopped'?"
    assert "\x1b[1;31merror\x1b[0m" in painted and "\x1b[36mhelp\x1b[0m" in painted
    # what a pipe receives (typer's runner is not a terminal): no escape codes
    from typer.testing import CliRunner

    from golsc_rules.cli.main import app

    monkeypatch.delenv("FORCE_COLOR")
    from conftest import REPO

    out = CliRunner().invoke(app, ["lint", str(REPO / "docs" / "examples" / "typo.rules")])
    assert out.exit_code == 1 and "V201" in out.stdout and "\x1b[" not in out.stdout
