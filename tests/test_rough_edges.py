"""Rough edges a new user hits (issue 9): exit codes as documented, strict scene files, and a
deterministic solver budget. In-process through typer's runner, to stay fast."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from conftest import CLEAN_RULES, invoke, write_corpus

BAD_RULE = ('rule TS-009 "t"\n  handbook "Right-of-way and intersections > X"\n'
            '  fol forall x. Vehicle(x) & Stoped(x) -> must Stop(x)\n')
SCENE = '{"entities": {"v1": "vehicle", "p1": "pedestrian"},\n "facts": ["Stopped(v1)"]}\n'
ROUND = '{"entities": {"v1": "vehicle"}, "views": {"v1": ["Stopped(v1)"]}}\n'


cli = invoke


@pytest.fixture
def broken(tmp_path: Path) -> Path:
    """A corpus with one clean file and one rule with an unknown predicate."""
    return write_corpus(tmp_path / "broken", {"clean.rules": CLEAN_RULES, "bad.rules": BAD_RULE})


# ---- 1. exit codes: 0 clean, 1 findings, 2 usage or bad input -------------------------------
def test_facts_of_a_missing_file_exits_2(clean, tmp_path):
    r = cli("facts", tmp_path / "nope.txt", "--vocab", clean / "vocab")
    assert r.code == 2, r.output
    assert "E110" in r.stderr and "nope.txt" in r.stderr


def test_facts_of_a_folder_exits_2(clean, tmp_path):
    r = cli("facts", tmp_path, "--vocab", clean / "vocab")
    assert r.code == 2, r.output
    assert "E110" in r.stderr


def test_facts_with_a_broken_vocabulary_exits_2(tmp_path):
    root = write_corpus(tmp_path / "c", vocab='sort a "a"\nobservable P(a\n')
    scene = tmp_path / "scene.txt"
    scene.write_text("P(x)\n", encoding="utf-8")
    r = cli("facts", scene, "--syntax", "fol", "--vocab", root / "vocab")
    assert r.code == 2, r.output
    assert "E100" in r.stderr


def test_facts_findings_in_the_scene_still_exit_1(clean, tmp_path):
    scene = tmp_path / "scene.txt"
    scene.write_text("Stoped(v1)\n", encoding="utf-8")
    r = cli("facts", scene, "--syntax", "fol", "--vocab", clean / "vocab")
    assert r.code == 1, r.output
    assert re.search(r"scene\.txt:1:1: V201", r.stderr), r.stderr


def _inputs(tmp_path: Path) -> tuple[Path, Path]:
    scene, rnd = tmp_path / "scene.json", tmp_path / "round.json"
    scene.write_text(SCENE, encoding="utf-8")
    rnd.write_text(ROUND, encoding="utf-8")
    return scene, rnd


COMMANDS = {
    "show": lambda c, s, r: ["show", "TS-001", "--rules", c],
    "list": lambda c, s, r: ["list", "--rules", c],
    "prove": lambda c, s, r: ["prove", "--check", "consistency", "--rules", c],
    "prove --facts": lambda c, s, r: ["prove", "--facts", s, "MustStop(v1)", "--rules", c],
    "closure": lambda c, s, r: ["closure", "--facts", s, "--rules", c],
    "export": lambda c, s, r: ["export", "--to", "asp", "--rules", c],
    "test": lambda c, s, r: ["test", c, "--rules", c],
    "score": lambda c, s, r: ["score", r, "--rules", c],
    "round": lambda c, s, r: ["round", r, "--rules", c],
    "calibrate": lambda c, s, r: ["calibrate", r, "-o", s.with_name("p.json"), "--rules", c],
}


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_a_corpus_with_rule_errors_is_bad_input_for_every_command(broken, tmp_path, command):
    scene, rnd = _inputs(tmp_path)
    r = cli(*COMMANDS[command](broken, scene, rnd))
    assert r.code == 2, r.output
    assert re.search(r"bad\.rules:3:\d+: V201 error: unknown predicate 'Stoped'", r.stderr), \
        r.stderr
    assert "golsc-rules lint" in r.stderr


def test_lint_reports_rule_errors_as_findings(broken):
    r = cli("lint", broken)
    assert r.code == 1, r.output



# ---- 2. strict scene files --------------------------------------------------------------------
BAD_SCENES = [
    ("missing-facts", '{"entities": {"v1": "vehicle"}}', "E131", 1, 1,
     r'an empty scene has "facts": \[\]'),
    ("misspelt-facts", '{"entities": {"v1": "vehicle"},\n "fatcs": ["Stopped(v1)"]}', "E131", 2, 2,
     r"did you mean 'facts'\?"),
    ("unknown-key", '{"entities": {"v1": "vehicle"}, "facts": [],\n "weather": "rain"}', "E131",
     2, 2, r"the keys of a scene are"),
    ("views-in-a-scene", '{"entities": {"v1": "vehicle"}, "facts": [],\n "views": {}}', "E131",
     2, 2, r"golsc-rules round"),
    ("duplicate-entity", '{"entities": {"v1": "vehicle",\n  "v1": "pedestrian"}, "facts": []}',
     "E154", 2, 3, r"merge"),
    ("duplicate-key", '{"entities": {"v1": "vehicle"}, "facts": [],\n "facts": ["Stopped(v1)"]}',
     "E154", 2, 2, r"merge"),
    ("facts-not-a-list", '{"entities": {"v1": "vehicle"},\n "facts": "Stopped(v1)"}', "E131", 2, 2,
     r"\"facts\": \[\"Stopped"),
]


@pytest.mark.parametrize("name,text,code,line,col,hint", BAD_SCENES,
                         ids=[b[0] for b in BAD_SCENES])
def test_bad_scene_keys_are_located_errors(clean, tmp_path, name, text, code, line, col, hint):
    scene = tmp_path / f"{name}.json"
    scene.write_text(text, encoding="utf-8")
    r = cli("closure", "--facts", scene, "--rules", clean)
    assert r.code == 2, r.output
    assert re.search(rf"{name}\.json:{line}:{col}: {code} error: ", r.stderr), r.stderr
    assert re.search(r"help: .*" + hint, r.stderr), r.stderr


def test_bad_scene_keys_in_prove_facts(clean, tmp_path):
    scene = tmp_path / "s.json"
    scene.write_text('{"entities": {"v1": "vehicle"},\n "fact": ["Stopped(v1)"]}', encoding="utf-8")
    r = cli("prove", "--facts", scene, "MustStop(v1)", "--rules", clean)
    assert r.code == 2, r.output
    assert re.search(r"s\.json:2:2: E131 error: unknown key 'fact'", r.stderr), r.stderr
    assert "did you mean 'facts'?" in r.stderr


def test_a_scene_with_name_and_description_is_accepted(clean, tmp_path):
    scene = tmp_path / "s.json"
    scene.write_text('{"name": "n", "description": "d", "entities": {"v1": "vehicle"},\n'
                     ' "facts": ["Stopped(v1)"]}', encoding="utf-8")
    r = cli("closure", "--facts", scene, "--rules", clean)
    assert r.code == 0, r.output


# ---- 3. a deterministic budget: prove --rlimit ------------------------------------------------
def test_prove_rlimit_gives_the_same_report_twice_and_unknown_where_it_is_hit():
    args = ("prove", "--check", "consistency,conflicts", "--rlimit", "2000",
            "--rules", "docs/examples/prove/conflict.rules")
    first, second = cli(*args), cli(*args)
    assert first.code == 1, first.output
    assert first.stdout == second.stdout
    assert "Z506" in first.stdout and "resource limit" in first.stdout
    assert "proved" not in first.stdout and "passed" not in first.stdout
    assert first.stdout.splitlines()[-1] == "2 rules: unknown"


def test_prove_rlimit_large_enough_answers(tmp_path):
    r = cli("prove", "--rlimit", "10000000", "--rules", "docs/examples/prove/fixed.rules")
    assert r.code == 0, r.output
    assert r.stdout.splitlines()[-1] == "2 rules: passed up to 4 entities"


def test_prove_rlimit_must_be_positive():
    r = cli("prove", "--rlimit", "0", "--rules", "docs/examples/prove/fixed.rules")
    assert r.code == 2, r.output
