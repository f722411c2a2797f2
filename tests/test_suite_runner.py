"""`golsc-rules test`: the bundled regression suite passes, planted failures are explained, the
JUnit file parses, coverage is counted, bad input exits 2 with located diagnostics."""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from conftest import run_cli, write_corpus

from golsc_rules.closure import compile_program
from golsc_rules.ir.cases import load_cases
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.resources import corpus_dir
from golsc_rules.testing import run_suite
from golsc_rules.testing.report import render_junit, render_text

SUMMARY = re.compile(r"^(\d+) passed, (\d+) failed$")
OWN_FILES = ("10-right-of-way", "11-roundabouts", "12-signals-and-signs", "13-turns-and-rail")

# A scene in which RW-008 fires: v1 at an uncontrolled crossing, v2 already inside, paths cross.
RW008 = ("  entities v1: vehicle, v2: vehicle\n"
         "  facts AtUncontrolledIntersection(v1), CrossTraffic(v2, v1), PathsCross(v1, v2)")
PLANTED = f'''\
test RW-008-missing "planted: the cross traffic is not inside the intersection yet"
{RW008}
  expect MustYield(v1, v2) by RW-008

test RW-008-siren "planted: the siren lifts the yield, but the case expects it"
{RW008}, InsideIntersection(v2), EmergencyMode(v1)
  expect MustYield(v1, v2)

test RW-008-follows "planted: a rejected goal that follows"
{RW008}, InsideIntersection(v2)
  reject MustYield(v1, v2)

test RW-008-wrong-rule "planted: the proof uses RW-008, the case names RW-009"
{RW008}, InsideIntersection(v2)
  expect MustYield(v1, v2) by RW-009

test RW-029c-chain "planted: the yield that RW-029c builds on does not follow"
{RW008}, ~CanSee(v1, v2)
  expect MustSlow(v1) by RW-029c

test RW-008-ok "a passing case among the planted ones"
{RW008}, InsideIntersection(v2)
  expect MustYield(v1, v2) by RW-008
'''


@pytest.fixture(scope="module")
def bundled() -> Corpus:
    corpus, _ = load_corpus()
    return corpus


def last_line(text: str) -> str:
    return text.strip().splitlines()[-1]


def case_block(output: str, case_id: str) -> str:
    """The lines a case prints: its PASS/FAIL line and the indented lines below it."""
    lines = output.splitlines()
    start = next(i for i, line in enumerate(lines) if line.split()[1:2] == [case_id])
    end = next((i for i in range(start + 1, len(lines)) if not lines[i].startswith(" ")),
               len(lines))
    return "\n".join(lines[start:end])


def planted(tmp_path: Path, text: str = PLANTED) -> Path:
    path = tmp_path / "planted.tests"
    path.write_text(text, encoding="utf-8")
    return path


# ---- the bundled suite -------------------------------------------------------------------------
def test_bundled_suite_passes_and_writes_junit(tmp_path):
    junit = tmp_path / "suite.xml"
    r = run_cli("test", "--junit", junit)
    assert r.code == 0, r.output
    m = SUMMARY.match(last_line(r.stdout))
    assert m and int(m.group(1)) > 0 and m.group(2) == "0", r.stdout
    assert re.search(r"^coverage: \d+ of \d+ rules exercised$", r.stdout, re.MULTILINE)
    root = ET.parse(junit).getroot()
    cases = root.findall(".//testcase")
    assert len(cases) == int(m.group(1))
    assert root.findall(".//failure") == []
    assert len({c.get("name") for c in cases}) == len(cases)


def test_every_rule_of_files_10_to_13_has_a_positive_and_a_negative_case(bundled):
    ids = {r.id for r in bundled.rules}
    cases, diags = load_cases([corpus_dir() / "tests" / f"{f}.tests" for f in OWN_FILES],
                              bundled.vocabulary, bundled.english, ids)
    assert diags == []
    own = [r.id for r in bundled.rules
           if r.span is not None and Path(r.span.path).stem in OWN_FILES]
    assert len(own) == 107
    for rid in own:
        pos = [c for c in cases if c.id == f"{rid}-pos"]
        assert pos and any(g.expected and rid in g.by for g in pos[0].goals), rid
        neg = [c for c in cases if c.id.startswith(f"{rid}-neg-")]
        assert neg and all(not g.expected for c in neg for g in c.goals), rid


def test_every_rule_of_files_10_to_13_is_exercised(bundled):
    engine = compile_program(bundled)
    paths = [corpus_dir() / "tests" / f"{f}.tests" for f in OWN_FILES]
    cases, _ = load_cases(paths, bundled.vocabulary, bundled.english,
                          {r.id for r in bundled.rules})
    result = run_suite(engine, cases, [r.id for r in bundled.rules])
    assert result.failed == 0, [c.case_id for c in result.cases if not c.passed]
    own = {r.id for r in bundled.rules if r.span and Path(r.span.path).stem in OWN_FILES}
    assert own <= set(result.exercised)


# ---- planted failures ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def planted_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("planted")
    path = planted(folder)
    junit = folder / "planted.xml"
    return run_cli("test", path, "--junit", junit), junit


def test_planted_failures_exit_1_with_the_summary(planted_run):
    r, _ = planted_run
    assert r.code == 1, r.output
    assert last_line(r.stdout) == "1 passed, 5 failed"
    assert "PASS RW-008-ok" in r.stdout
    assert "Traceback" not in r.output


def test_a_missing_premise_is_named(planted_run):
    block = case_block(planted_run[0].stdout, "RW-008-missing")
    assert block.startswith("FAIL RW-008-missing")
    assert "planted.tests:1:1" in block
    assert "expected MustYield(v1, v2) to follow, but it does not" in block
    assert "RW-008: missing InsideIntersection(v2) (not in the scene)" in block


def test_an_exception_that_holds_is_named(planted_run):
    block = case_block(planted_run[0].stdout, "RW-008-siren")
    assert "RW-008: exception holds: EmergencyMode(v1)" in block


def test_a_rejected_goal_that_follows_shows_its_derivation(planted_run):
    block = case_block(planted_run[0].stdout, "RW-008-follows")
    assert "expected MustYield(v1, v2) not to follow, but it does" in block
    assert "MustYield(v1, v2) by RW-008" in block
    assert "from Vehicle(v1), AtUncontrolledIntersection(v1)" in block


def test_a_proof_without_the_required_rule_fails(planted_run):
    block = case_block(planted_run[0].stdout, "RW-008-wrong-rule")
    assert "MustYield(v1, v2) follows, but no proof uses RW-009" in block
    assert "MustYield(v1, v2) by RW-008" in block


def test_a_missing_derived_premise_is_explained_one_level_down(planted_run):
    block = case_block(planted_run[0].stdout, "RW-029c-chain")
    assert "RW-029c: missing MustYield(v1, v2) (does not follow)" in block
    assert re.search(r"^ +RW-008: missing InsideIntersection\(v2\)", block, re.MULTILINE)


def test_junit_of_planted_failures(planted_run):
    _, junit = planted_run
    root = ET.parse(junit).getroot()
    cases = {c.get("name"): c for c in root.iter("testcase")}
    assert len(cases) == 6
    assert cases["RW-008-ok"].find("failure") is None
    failure = cases["RW-008-follows"].find("failure")
    assert failure is not None
    assert failure.get("message") == "expected MustYield(v1, v2) not to follow, but it does"
    assert "MustYield(v1, v2) by RW-008" in (failure.text or "")
    assert root.find("testsuite").get("failures") == "5"


def test_verbose_shows_the_proof_of_a_pass(tmp_path):
    ok = PLANTED[PLANTED.index('test RW-008-ok'):]
    r = run_cli("test", planted(tmp_path, ok), "-v")
    assert r.code == 0, r.output
    block = case_block(r.stdout, "RW-008-ok")
    assert "ok expect MustYield(v1, v2) by RW-008: follows" in block
    assert "unless (none known): InsideIntersection(v1) | RailVehicle(v1) | EmergencyMode(v1)" \
        in block
    quiet = run_cli("test", planted(tmp_path, ok))
    assert case_block(quiet.stdout, "RW-008-ok").count("\n") == 0


def test_json_format(tmp_path):
    r = run_cli("test", planted(tmp_path), "--format", "json")
    assert r.code == 1
    data = json.loads(r.stdout)
    assert data["summary"] == {"passed": 1, "failed": 5}
    by_id = {c["id"]: c for c in data["cases"]}
    goal = by_id["RW-008-siren"]["goals"][0]
    assert goal["follows"] is False and goal["passed"] is False
    assert "RW-008: exception holds: EmergencyMode(v1)" in goal["missing"]
    proof = by_id["RW-008-ok"]["goals"][0]["proof"]
    assert proof["rule"] == "RW-008" and proof["atom"] == "MustYield(v1, v2)"
    assert data["coverage"]["exercised_ids"] == ["RW-008"]
    assert data["coverage"]["exercised"] == 1 and len(data["coverage"]["uncovered"]) > 100


def test_output_is_deterministic(tmp_path):
    path = planted(tmp_path)
    a = run_cli("test", path, "-v", "--junit", tmp_path / "a.xml")
    b = run_cli("test", path, "-v", "--junit", tmp_path / "b.xml")
    assert a.stdout == b.stdout
    assert (tmp_path / "a.xml").read_bytes() == (tmp_path / "b.xml").read_bytes()


# ---- coverage with another corpus (--rules / --vocab) ------------------------------------------
OWN_CASES = '''\
test TS-001-pos "a vehicle yields to a pedestrian in its path"
  entities v1: vehicle, p1: pedestrian
  facts InPathOf(p1, v1)
  expect MustYield(v1, p1) by TS-001

test TS-001-neg "a pedestrian in nobody's path"
  entities v1: vehicle, p1: pedestrian
  reject MustYield(v1, p1)
'''


def test_rules_and_vocab_options_and_coverage(tmp_path):
    corpus = write_corpus(tmp_path / "corpus")
    cases = tmp_path / "own.tests"
    cases.write_text(OWN_CASES, encoding="utf-8")
    r = run_cli("test", cases, "--rules", corpus / "rules", "--vocab", corpus / "vocab")
    assert r.code == 0, r.output
    assert "coverage: 1 of 4 rules exercised" in r.stdout
    assert "uncovered: TS-002, TS-003, TS-004" in r.stdout
    assert last_line(r.stdout) == "2 passed, 0 failed"


def test_a_rejected_goal_does_not_count_as_coverage(tmp_path):
    corpus = write_corpus(tmp_path / "corpus")
    cases = tmp_path / "own.tests"
    cases.write_text(OWN_CASES.replace("expect MustYield(v1, p1) by TS-001",
                                       "reject MustYield(v1, p1)"), encoding="utf-8")
    r = run_cli("test", cases, "--rules", corpus / "rules", "--vocab", corpus / "vocab")
    assert r.code == 1
    assert "coverage: 0 of 4 rules exercised" in r.stdout


# ---- a proof through a rule that the engine did not keep -------------------------------------
TWO_WAYS = '''\
rule TS-010 "Stop for a pedestrian in the path"
  handbook "Right-of-way and intersections > X"
  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> must Stop(x)

rule TS-011 "Stop when a crossing path is hidden"
  handbook "Right-of-way and intersections > X"
  fol forall x, y. Vehicle(x) & PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x)

rule TS-012 "A stopped vehicle yields"
  handbook "Right-of-way and intersections > X"
  fol forall x, y. must Stop(x) & PathsCross(x, y) -> must Yield(x, y)
'''


def test_by_accepts_any_proof_that_uses_the_rule(make_corpus, tmp_path):
    corpus, diags = load_corpus([make_corpus({"two.rules": TWO_WAYS}) / "rules"])
    assert not [d for d in diags if d.severity.value == "error"], diags
    engine = compile_program(corpus)
    text = '''\
test both "both rules conclude must Stop(v1); each can be named"
  entities v1: vehicle, p1: pedestrian
  facts InPathOf(p1, v1), PathsCross(v1, p1), ~CanSee(v1, p1)
  expect MustStop(v1) by TS-010
  expect MustStop(v1) by TS-011
  expect MustYield(v1, p1) by TS-012, TS-010
  expect MustYield(v1, p1) by TS-012, TS-011
'''
    cases, diags = load_cases([planted(tmp_path, text)], corpus.vocabulary, corpus.english,
                              {r.id for r in corpus.rules})
    assert diags == []
    result = run_suite(engine, cases, [r.id for r in corpus.rules])
    goals = result.cases[0].goals
    assert [g.passed for g in goals] == [True] * 4, render_text(result, True)
    assert [g.proof.rule_ids() for g in goals[2:]] == [("TS-012", "TS-010"),
                                                        ("TS-012", "TS-011")]
    assert result.exercised == ("TS-010", "TS-011", "TS-012")
    assert "testcase" in render_junit(result)


# ---- bad input ----------------------------------------------------------------------------------
@pytest.mark.parametrize("text, code, where", [
    ('test RW-008-x "no expectation"\n  entities v1: vehicle\n', "E142", ":1:1:"),
    ('test RW-008-x "unknown rule"\n  entities v1: vehicle\n  expect MustStop(v1) by RW-999\n',
     "E141", ":3:26:"),
    (('test RW-008-x "a"\n  entities v1: vehicle\n  expect MustStop(v1)\n'
      'test RW-008-x "b"\n  entities v1: vehicle\n  expect MustStop(v1)\n'), "E143", ":4:1:"),
    ('test RW-008-x "not a goal"\n  entities v1: vehicle\n  expect Stopped(v1)\n', "E140",
     ":3:10:"),
    ('test RW-008-x "syntax"\n  entities v1 vehicle\n', "E100", ":2:15:"),
    ('test RW-008-x "goal entity"\n  entities v1: vehicle\n  expect MustStop(v9)\n', "E136",
     ":3:10:"),
    ('test RW-008-x "goal sort"\n  entities p1: pedestrian\n  expect MustCreep(p1)\n', "V203",
     ":3:10:"),
])
def test_bad_case_files_exit_2_with_located_diagnostics(tmp_path, text, code, where):
    r = run_cli("test", planted(tmp_path, text), cwd=tmp_path)
    assert r.code == 2, r.output
    assert f"planted.tests{where} {code} error:" in r.stderr, r.stderr
    assert "help:" in r.stderr
    assert "Traceback" not in r.output and "passed" not in r.stdout


def test_a_missing_path_exits_2(tmp_path):
    r = run_cli("test", tmp_path / "nope.tests")
    assert r.code == 2
    assert "no such file or folder" in r.stderr and "help:" in r.stderr


def test_a_folder_without_test_files_exits_2(tmp_path):
    r = run_cli("test", tmp_path)
    assert r.code == 2
    assert "no .tests files found" in r.stderr


def test_a_file_without_cases_exits_2(tmp_path):
    r = run_cli("test", planted(tmp_path, "# only a comment\n"))
    assert r.code == 2
    assert "E110 error: no test cases in" in r.stderr


def test_rules_with_errors_exit_2_with_their_diagnostics(make_corpus, tmp_path):
    bad = make_corpus('rule TS-001 "t"\n  handbook "Right-of-way and intersections > X"\n'
                      '  fol forall x. Vehicle(x) & Stoped(x) -> must Stop(x)\n')
    r = run_cli("test", planted(tmp_path, OWN_CASES), "--rules", bad / "rules")
    assert r.code == 2, r.output
    assert re.search(r"test\.rules:3:\d+: V201 error: unknown predicate 'Stoped'", r.stderr)


def test_an_unwritable_junit_file_exits_2(tmp_path):
    ok = PLANTED[PLANTED.index('test RW-008-ok'):]
    r = run_cli("test", planted(tmp_path, ok), "--junit", tmp_path / "no" / "such" / "dir.xml")
    assert r.code == 2
    assert "cannot write" in r.stderr
