"""The installed command, run as a subprocess: lint, its formats and selection, show, list, help."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from conftest import CLEAN_RULES, run_cli, write_corpus
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.lint.registry import all_rules
from golsc_rules.lint.runner import lint

H = 'rule TS-{n} "t{n}"\n  handbook "Pedestrians and crosswalks > X"\n'
FINDINGS = (
    H.format(n="101") + "  fol forall x, y. Vehicle(x) & Pedestrian(x) -> must Stop(x)\n"  # V203, Q303
    + H.format(n="102") + "  fol forall x. Vehicle(x) & InPathOff(x, x) -> must Stop(x)\n"  # V201
    + 'rule TS-103 "t"\n  fol forall x. Stopped(x) -> must Proceed(x)\n'  # R403
)


@pytest.fixture
def findings(tmp_path: Path) -> Path:
    return write_corpus(tmp_path / "findings", {"clean.rules": CLEAN_RULES, "bad.rules": FINDINGS})


def no_traceback(r) -> None:
    assert "Traceback" not in r.output and "internal error:" not in r.output, r.output


# ---- lint: exit codes and text output ---------------------------------------------------------
def test_lint_clean_corpus_exits_0(clean):
    r = run_cli("lint", clean)
    assert r.code == 0, r.output
    assert r.stdout.strip() == "4 rules in 1 file: 0 errors, 0 warnings"
    assert r.stderr == ""


def test_lint_a_single_clean_file_exits_0(clean):
    r = run_cli("lint", clean / "rules" / "clean.rules", "--vocab", clean / "vocab")
    assert r.code == 0, r.output


def test_lint_with_findings_exits_1(findings):
    r = run_cli("lint", findings)
    assert r.code == 1, r.output
    no_traceback(r)
    out = r.stdout
    assert re.search(r"bad\.rules:3:33: V203 error: 'x' must be a pedestrian here", out)
    assert re.search(r"bad\.rules:3:17: Q303 warning: variable 'y' is quantified but never used",
                     out)
    assert re.search(r"bad\.rules:6:30: V201 error: unknown predicate 'InPathOff'", out)
    assert "help: did you mean 'InPathOf'?" in out
    assert re.search(r"bad\.rules:7:6: R403 error", out)
    # the source line and a caret under the finding
    assert "   6 |   fol forall x. Vehicle(x) & InPathOff(x, x) -> must Stop(x)\n" \
           + " " * 36 + "^^^^^^^^^" in out
    assert out.rstrip().endswith("5 rules in 2 files: 3 errors, 1 warning")


def test_warnings_alone_are_findings(make_corpus):
    root = make_corpus(CLEAN_RULES + H.format(n="200")
                       + "  fol forall x, y. Stopped(x) -> may Proceed(x)\n")
    r = run_cli("lint", root)
    assert r.code == 1, r.output
    assert "0 errors, 1 warning" in r.stdout


def test_lint_paths_are_relative_to_the_working_folder(findings):
    r = run_cli("lint", "rules", "--vocab", "vocab", cwd=findings)
    assert r.code == 1
    assert re.search(r"^rules/bad\.rules:3:33: V203", r.stdout, re.M), r.stdout


# ---- output formats ---------------------------------------------------------------------------
def test_json_format(findings):
    r = run_cli("lint", findings, "--format", "json")
    assert r.code == 1
    data = json.loads(r.stdout)
    assert {(d["code"], d["location"]["line"], d["location"]["col"]) for d in data} == {
        ("V203", 3, 33), ("Q303", 3, 17), ("V201", 6, 30), ("R403", 7, 6)}
    for d in data:
        assert set(d) == {"code", "severity", "message", "location", "help"}
        assert d["severity"] in ("error", "warning") and d["message"] and d["help"]
        assert Path(d["location"]["path"]).name == "bad.rules"
        assert d["location"]["end_line"] >= d["location"]["line"]


def test_json_format_when_clean(clean):
    r = run_cli("lint", clean, "--format", "json")
    assert r.code == 0 and json.loads(r.stdout) == []


def test_sarif_format(findings):
    r = run_cli("lint", findings, "--format", "sarif")
    assert r.code == 1
    doc = json.loads(r.stdout)
    assert doc["version"] == "2.1.0" and "sarif" in doc["$schema"]
    (run,) = doc["runs"]
    driver = run["tool"]["driver"]
    assert driver["name"] == "golsc-rules"
    assert {rule["id"] for rule in driver["rules"]} == set(all_rules())
    results = run["results"]
    assert {x["ruleId"] for x in results} == {"V203", "Q303", "V201", "R403"}
    for x in results:
        assert x["level"] in ("error", "warning") and x["message"]["text"]
        region = x["locations"][0]["physicalLocation"]["region"]
        assert region["startLine"] >= 1 and region["startColumn"] >= 1
        uri = x["locations"][0]["physicalLocation"]["artifactLocation"]["uri"]
        assert uri.endswith("bad.rules")


GITHUB = re.compile(r"^::(error|warning) file=([^,]+),line=(\d+),col=(\d+),endLine=(\d+),"
                    r"endColumn=(\d+),title=([A-Z]\d{3})::([A-Z]\d{3}) .+$")


def test_github_format(findings):
    r = run_cli("lint", findings, "--format", "github")
    assert r.code == 1
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 4
    seen = set()
    for line in lines:
        m = GITHUB.match(line)
        assert m, line
        level, path, ln, col, _, _, title, code = m.groups()
        assert title == code and path.endswith("bad.rules")
        assert level == ("warning" if code == "Q303" else "error")
        seen.add((code, int(ln), int(col)))
    assert seen == {("V203", 3, 33), ("Q303", 3, 17), ("V201", 6, 30), ("R403", 7, 6)}


def test_github_format_when_clean(clean):
    r = run_cli("lint", clean, "--format", "github")
    assert r.code == 0 and r.stdout.strip() == ""


# ---- selection --------------------------------------------------------------------------------
def codes(findings: Path, *args: str) -> tuple[int, set[str]]:
    r = run_cli("lint", findings, "--format", "json", *args)
    no_traceback(r)
    return r.code, {d["code"] for d in json.loads(r.stdout)}


@pytest.mark.parametrize("args,expected", [
    (("--select", "V203"), {"V203"}),
    (("--select", "V2"), {"V203", "V201"}),
    (("--select", "V"), {"V203", "V201"}),
    (("--select", "Q303,R403"), {"Q303", "R403"}),
    (("--select", "Q303", "--select", "R4"), {"Q303", "R403"}),
    (("--ignore", "V"), {"Q303", "R403"}),
    (("--ignore", "V201,Q"), {"V203", "R403"}),
    (("--select", "V", "--ignore", "V201"), {"V203"}),
])
def test_select_and_ignore(findings, args, expected):
    code, found = codes(findings, *args)
    assert found == expected and code == 1


def test_selecting_nothing_that_is_found_exits_0(findings):
    assert codes(findings, "--select", "R401") == (0, set())


# ---- show -------------------------------------------------------------------------------------
def test_show_fol(clean):
    r = run_cli("show", "TS-002", "--rules", clean)
    assert r.code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0] == "TS-002  Stop when you cannot see a road user whose path crosses yours"
    assert lines[1] == "  handbook: Right-of-way and intersections > Visibility"
    assert re.match(r"  defined:  .*clean\.rules:\d+:1$", lines[2])
    assert lines[3] == ("forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x) "
                        "unless EmergencyVehicle(x) & EmergencyMode(x)")


def test_show_english(clean):
    r = run_cli("show", "TS-001", "--as", "english", "--rules", clean)
    assert r.code == 0, r.output
    assert r.stdout.splitlines()[-1] == ("If x is a vehicle and a pedestrian y is in the path of "
                                         "x, then x must yield to y.")
    assert "  statute:  CVC 21950(a)" in r.stdout


def test_show_json(clean):
    r = run_cli("show", "TS-002", "--as", "json", "--rules", clean)
    assert r.code == 0, r.output
    data = json.loads(r.stdout)
    assert data["id"] == "TS-002" and data["modalities"] == ["must"]
    assert data["variables"] == {"x": "road_user", "y": "road_user"}
    assert data["fol"].startswith("forall x, y. PathsCross(x, y)")
    assert data["english"].startswith("If the paths of x and y cross")
    assert data["statutes"] == [] and data["source"] is None


def test_show_a_rule_with_an_implication_in_english(make_corpus):
    root = make_corpus(CLEAN_RULES + H.format(n="300")
                       + "  fol forall x. (Stopped(x) -> TurningLeft(x)) -> must Stop(x)\n")
    r = run_cli("show", "TS-300", "--as", "english", "--rules", root)
    assert r.code == 0, r.output
    assert r.stdout.splitlines()[-1] == ("If (if x is stopped then x is turning left), then x "
                                         "must stop.")
    data = json.loads(run_cli("show", "TS-300", "--as", "json", "--rules", root).stdout)
    assert data["fol"] == "forall x. (Stopped(x) -> TurningLeft(x)) -> must Stop(x)"


def test_show_an_unknown_rule(clean):
    r = run_cli("show", "TS-01", "--rules", clean)
    assert r.code == 2
    assert "no rule TS-01" in r.stderr and "did you mean" in r.stderr
    no_traceback(r)


# ---- list -------------------------------------------------------------------------------------
def test_list(clean):
    r = run_cli("list", "--rules", clean)
    assert r.code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[-1] == "4 rules"
    assert [line.split()[0] for line in lines[:-1]] == ["TS-001", "TS-002", "TS-003", "TS-004"]
    assert lines[0].split()[1] == "must" and lines[2].split()[1] == "may"
    assert lines[3].split()[1] == "should"
    assert lines[0].endswith("[Pedestrians and crosswalks > Crosswalks]")


@pytest.mark.parametrize("section", ["Right-of-way and intersections", "right-of-way", "RIGHT"])
def test_list_section(clean, section):
    r = run_cli("list", "--section", section, "--rules", clean)
    assert r.code == 0, r.output
    ids = [line.split()[0] for line in r.stdout.splitlines()[:-1]]
    assert ids == ["TS-002", "TS-003", "TS-004"] and r.stdout.endswith("3 rules\n")


def test_list_unknown_section(clean):
    r = run_cli("list", "--section", "Roundabouts", "--rules", clean)
    assert r.code == 2
    assert "no rule cites a section starting with 'Roundabouts'" in r.stderr
    assert "Pedestrians and crosswalks" in r.stderr  # the chapters are listed
    no_traceback(r)


# ---- facts ------------------------------------------------------------------------------------
def test_facts_english_and_fol(clean, tmp_path):
    scene = tmp_path / "scene.txt"
    scene.write_text("p1 is a pedestrian. P1 is in the path of v1.\n"
                     "it is not the case that v1 can see p1.\n", encoding="utf-8")
    r = run_cli("facts", scene, "--vocab", clean / "vocab")
    assert r.code == 0, r.output
    assert r.stdout.splitlines() == ["Pedestrian(p1)", "InPathOf(p1, v1)", "~CanSee(v1, p1)"]
    lits = tmp_path / "scene.fol"
    lits.write_text("Pedestrian(p1), ~CanSee(v1, p1), MustYield(v1, p1)", encoding="utf-8")
    r = run_cli("facts", lits, "--syntax", "fol", "--as", "english", "--vocab", clean / "vocab")
    assert r.code == 0, r.output
    assert r.stdout.splitlines() == ["p1 is a pedestrian.", "it is not the case that v1 can "
                                     "see p1.", "v1 must yield to p1."]


def test_facts_error_is_located(clean, tmp_path):
    scene = tmp_path / "scene.txt"
    scene.write_text("p1 is a pedestrian.\np1 is a giraffe.\n", encoding="utf-8")
    r = run_cli("facts", scene, "--vocab", clean / "vocab")
    assert r.code == 1
    assert re.search(r"scene\.txt:2:9: E100", r.stderr), r.stderr
    no_traceback(r)


# ---- help, version, codes ---------------------------------------------------------------------
@pytest.mark.parametrize("args", [("--help",), ("lint", "--help"), ("fmt", "--help"),
                                  ("show", "--help"), ("list", "--help"), ("-h",)])
def test_help_exits_0(args):
    r = run_cli(*args)
    assert r.code == 0, r.output
    assert "Usage" in r.stdout
    no_traceback(r)


def test_lint_help_lists_its_options():
    out = run_cli("lint", "--help").stdout
    for option in ("--select", "--ignore", "--format", "--vocab"):
        assert option in out


def test_no_arguments_shows_help():
    r = run_cli()
    assert r.code in (0, 2) and "Usage" in r.output


def test_version_needs_no_command():
    import golsc_rules

    r = run_cli("--version")
    assert r.code == 0 and r.stdout.strip() == f"golsc-rules {golsc_rules.__version__}"


def test_unknown_command_and_option():
    for args in (("frobnicate",), ("lint", "--frobnicate"), ("lint", "--format", "xml")):
        r = run_cli(*args)
        assert r.code == 2, r.output
        no_traceback(r)


def test_rules_lists_every_code():
    r = run_cli("rules")
    assert r.code == 0
    listed = [line.split()[0] for line in r.stdout.splitlines()]
    assert listed == list(all_rules())
    assert {"E100", "Q301", "V201", "R401", "R406"} <= set(listed)


# ---- the bundled corpus, from any folder ------------------------------------------------------
def test_lint_from_another_folder_uses_the_bundled_corpus(tmp_path):
    corpus, _ = load_corpus()
    expected = lint()
    r = run_cli("lint", cwd=tmp_path)
    no_traceback(r)
    assert r.code == (1 if expected.diagnostics else 0), r.output
    assert r.stdout.strip().splitlines()[-1] == (
        f"{len(corpus.rules)} rules in {len(corpus.files)} files: {expected.errors} errors, "
        f"{expected.warnings} warnings").replace(" 1 errors", " 1 error").replace(
        " 1 warnings", " 1 warning")


def test_list_and_show_from_another_folder(tmp_path):
    corpus, _ = load_corpus()
    r = run_cli("list", cwd=tmp_path)
    assert r.code == 0, r.output
    ids = [line.split()[0] for line in r.stdout.splitlines()[:-1]]
    assert ids == [rule.id for rule in corpus.rules]
    first = corpus.rules[0]
    r = run_cli("show", first.id, "--as", "json", cwd=tmp_path)
    assert r.code == 0, r.output
    assert json.loads(r.stdout)["title"] == first.title


def test_a_lone_file_against_the_bundled_vocabulary_has_no_usage_warnings(tmp_path):
    """V205/V206 judge a corpus's use of its own vocabulary, not one new file's."""
    path = tmp_path / "one.rules"
    path.write_text('rule EX-001 "Yield to a pedestrian in your path"\n'
                    '  handbook "Pedestrians and crosswalks > Crosswalks"\n'
                    "  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> "
                    "must Yield(x, y)\n", encoding="utf-8")
    r = run_cli("lint", str(path), cwd=tmp_path)
    assert r.code == 0, r.output
    assert r.stdout.strip() == "1 rule in 1 file: 0 errors, 0 warnings"
