"""Entailment queries (`prove --facts SCENE GOAL`): Z3 verdicts on the scene grounding, proof
trees, explanations of goals that do not follow, bad input, timeouts."""

from __future__ import annotations

import json
import random
from pathlib import Path

import pytest
from conftest import run_cli
from graphs import reach_rules

from golsc_rules.cli.prove_goal import render_text, run_goal
from golsc_rules.closure import compile_program
from golsc_rules.closure.generate import workload_rules, workload_scene, workload_vocabulary
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import lower
from golsc_rules.ir.scene import Scene
from golsc_rules.logic.entail import entail
from golsc_rules.logic.verdict import SZS

ALL_WAY = {"entities": {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian"},
           "facts": ["AtAllWayStop(v1)", "AtAllWayStop(v2)", "Stopped(v1)",
                     "CrossTraffic(v2, v1)", "ArrivedBefore(v2, v1)", "PathsCross(v1, v2)",
                     "InPathOf(p1, v2)", "~CanSee(v2, p1)"]}
CROSSWALK = {"entities": {"v1": "vehicle", "p1": "pedestrian"},
             "facts": ["InCrosswalk(p1)", "InPathOf(p1, v1)", "LimitLineAhead(v1)"]}


@pytest.fixture(scope="module")
def corpus():
    c, _ = load_corpus()
    return c


def scene_file(tmp_path: Path, data: dict, name: str = "scene.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def prove_json(corpus, capsys, path: Path, goal: str) -> tuple[int, dict]:
    """The exit code and the JSON output, without the solver time (the one varying field)."""
    code = run_goal(corpus, path, goal, "json", 10.0)
    out = json.loads(capsys.readouterr().out)
    assert out["verdict"].pop("seconds") >= 0
    return code, out


# ---- entailed goals: proof trees ----------------------------------------------------------------
def test_entailed_goal_has_a_proof_down_to_scene_facts(corpus, capsys, tmp_path):
    code, out = prove_json(corpus, capsys, scene_file(tmp_path, ALL_WAY), "MustYield(v1, v2)")
    assert code == 0 and out["entailed"] is True
    assert out["verdict"]["szs"] == "Theorem"
    proof = out["proof"]
    assert proof["atom"] == "MustYield(v1, v2)" and proof["rule"] == "RW-012b"
    assert {"Vehicle(v1)", "AtAllWayStop(v1)", "ArrivedBefore(v2, v1)"} <= set(proof["facts"])
    assert proof["premises"] == []
    assert proof["absent"][0] == "InsideIntersection(v1) | RailVehicle(v1) | EmergencyMode(v1)"


def test_modal_goal_syntax_must_yield_equals_named_goal(corpus, capsys, tmp_path):
    path = scene_file(tmp_path, ALL_WAY)
    named = prove_json(corpus, capsys, path, "MustYield(v1, v2)")
    spaced = prove_json(corpus, capsys, path, "must Yield(v1, v2)")
    assert named == spaced


def test_proof_tree_nests_a_derived_premise(corpus, capsys, tmp_path):
    code, out = prove_json(corpus, capsys, scene_file(tmp_path, CROSSWALK),
                           "must not StopInCrosswalk(v1)")
    assert code == 0, out
    proof = out["proof"]
    assert proof["atom"] == "MustNotStopInCrosswalk(v1)" and proof["rule"] == "PD-006"
    assert "LimitLineAhead(v1)" in proof["facts"]
    [premise] = proof["premises"]
    assert premise["atom"] == "MustYield(v1, p1)" and premise["premises"] == []
    assert "InCrosswalk(p1)" in premise["facts"]


def test_text_proof_lists_rules_facts_and_absent_exceptions(corpus, capsys, tmp_path):
    code = run_goal(corpus, scene_file(tmp_path, CROSSWALK), "MustStop(v1)", "text", 10.0)
    out = capsys.readouterr().out
    assert code == 0
    lines = out.splitlines()
    assert lines[0].startswith("MustStop(v1): entailed (Theorem")
    assert "  MustStop(v1)  by PD-006" in lines
    assert "    fact LimitLineAhead(v1)" in lines
    assert any(line.startswith("    MustYield(v1, p1)  by ") for line in lines)
    assert lines[-1] == "rules used: PD-003, PD-006"


def test_recursive_rules_give_a_well_founded_proof():
    must = F.Modality.MUST
    rules = reach_rules(blocked=False, loop=False)
    from golsc_rules.ir.vocabulary import Vocabulary

    program = lower(rules)
    edges = [("n0", "n1"), ("n1", "n2"), ("n2", "n0"), ("n2", "n3")]
    facts = tuple(GroundLiteral(F.Atom("Edge", e)) for e in edges)
    scene = Scene(tuple((f"n{i}", "node") for i in range(5)), facts)
    vocab = Vocabulary({}, {}, frozenset(), ())
    goal = GroundLiteral(F.Atom("Reach", ("n0", "n3")), modality=must)
    result = entail(vocab, program, scene, goal)
    assert result.entailed and result.proof is not None
    depth, node = 1, result.proof
    while node.premises:
        [node] = node.premises
        depth += 1
    assert depth == 3 and node.rule_id == "TC-001" and node.facts == ("Edge(n0, n1)",)
    unreachable = entail(vocab, program, scene,
                         GroundLiteral(F.Atom("Reach", ("n3", "n0")), modality=must))
    assert unreachable.verdict.status is SZS.COUNTER_SATISFIABLE


# ---- goals that do not follow -------------------------------------------------------------------
def test_goal_blocked_by_an_exception_names_the_exception(corpus, capsys, tmp_path):
    code, out = prove_json(corpus, capsys, scene_file(tmp_path, ALL_WAY), "MayProceed(v1)")
    assert code == 1 and out["entailed"] is False and out["proof"] is None
    assert out["verdict"]["szs"] == "CounterSatisfiable"
    why = {a["rule"]: a for a in out["why_not"]}
    assert why["RW-012c"]["blocked_by"] == ["MustYield(v1, v2)"]
    assert why["RW-012c"]["fails"] == []
    assert why["TS-010a"]["fails"] == ["FacesGreen(v1) (not reported)"]


def test_goal_with_a_missing_fact_names_the_failing_premise(corpus, capsys, tmp_path):
    code = run_goal(corpus, scene_file(tmp_path, ALL_WAY), "MustYield(v2, p1)", "text", 10.0)
    out = capsys.readouterr().out
    assert code == 1
    assert out.startswith("MustYield(v2, p1): not entailed (CounterSatisfiable")
    assert "  PD-003 (x = v2, y = p1): fails: InCrosswalk(p1) (not reported)" in out
    assert "... and" in out  # the text keeps the closest rules; json has them all


def test_goal_no_rule_concludes(corpus, capsys, tmp_path):
    code = run_goal(corpus, scene_file(tmp_path, ALL_WAY), "MustNotProceed(v1)", "text", 10.0)
    out = capsys.readouterr().out
    assert code == 1 and "no rule concludes MustNotProceed" in out


def test_sort_guard_failure_says_what_the_entity_is(corpus, capsys, tmp_path):
    code, out = prove_json(corpus, capsys, scene_file(tmp_path, ALL_WAY), "MustStop(p1)")
    assert code == 1
    why = {a["rule"]: a for a in out["why_not"]}
    assert "Vehicle(p1) (p1 is a pedestrian)" in why["RW-012"]["fails"]


# ---- bad input: exit 2, located, no traceback --------------------------------------------------
@pytest.mark.parametrize("goal, expected", [
    ("MustYeld(v1, v2)", "<goal>:1:1: V201 error: unknown predicate 'MustYeld'"),
    ("MustYield(v1, v9)", "<goal>:1:1: E136 error: unknown entity 'v9'"),
    ("InPathOf(p1, v2)", "<goal>:1:1: E140 error: goal InPathOf(p1, v2) is not a conclusion"),
    ("must Yield(v1", "<goal>:1:14: E100 error: syntax error"),
    ("MustYield(v1, v2), MustStop(v1)", "<goal>:1:1: E120 error: a goal is one modal atom"),
    ("MustYield(v1)", "<goal>:1:1: V202 error: 'Yield' takes 2 arguments"),
])
def test_bad_goal_is_a_located_usage_error(corpus, capsys, tmp_path, goal, expected):
    code = run_goal(corpus, scene_file(tmp_path, ALL_WAY), goal, "text", 10.0)
    captured = capsys.readouterr()
    assert code == 2 and captured.out == ""
    assert captured.err.startswith(expected), captured.err
    assert "help:" in captured.err and "Traceback" not in captured.err


def test_bad_scene_is_a_located_usage_error(corpus, capsys, tmp_path):
    path = tmp_path / "bad.json"
    path.write_text('{"entities": {"v1": "vehicle"}, "facts": ["Stoped(v1)"]}', encoding="utf-8")
    code = run_goal(corpus, path, "MustStop(v1)", "text", 10.0)
    err = capsys.readouterr().err
    assert code == 2 and f"{path}:1:" in err and "V201" in err and "Stopped" in err


def test_missing_scene_file_is_a_usage_error(corpus, capsys, tmp_path):
    code = run_goal(corpus, tmp_path / "nope.json", "MustStop(v1)", "text", 10.0)
    err = capsys.readouterr().err
    assert code == 2 and "E110" in err and "cannot read" in err


def test_goal_entity_of_the_wrong_sort_is_a_usage_error(corpus, capsys, tmp_path):
    data = {"entities": {"v1": "vehicle", "i1": "intersection"}, "facts": []}
    code = run_goal(corpus, scene_file(tmp_path, data), "MustStop(i1)", "text", 10.0)
    err = capsys.readouterr().err
    assert code == 2 and "V203 error: 'i1' is a" in err


# ---- solver discipline ----------------------------------------------------------------------
def test_a_timeout_is_never_entailed():
    """A 1 ms budget on ever larger scenes: each answer is a Timeout (never entailed, no
    proof) or the right one, and some answer is a Timeout."""
    vocab = workload_vocabulary()
    program = lower(workload_rules(vocab, seed=3), vocab)
    engine = compile_program(program)
    rng = random.Random(5)
    statuses = []
    for n in (60, 150, 300):
        scene = workload_scene(vocab, rng, n, True)
        atom = engine.closure(scene).atoms()[0]
        modality, action = next((m, atom.pred[len(p):]) for p, m in F.MODAL_PREFIXES
                                if atom.pred.startswith(p))
        goal = GroundLiteral(F.Atom(action, atom.args), modality=modality)
        slow = entail(vocab, program, scene, goal, timeout=0.001)
        statuses.append(slow.verdict.status)
        if slow.verdict.status is SZS.TIMEOUT:
            assert not slow.entailed and slow.proof is None and slow.attempts == ()
            text = render_text(slow, scene)
            assert text.startswith(f"{slow.goal}: unknown (Timeout")
            assert text.endswith("not reported as entailed")
            assert slow.to_json()["entailed"] is False
            assert entail(vocab, program, scene, goal, timeout=10.0).entailed
            break
        assert slow.verdict.status is SZS.THEOREM and slow.proof is not None
    assert SZS.TIMEOUT in statuses, statuses


def test_json_and_text_are_deterministic(corpus, capsys, tmp_path):
    path = scene_file(tmp_path, ALL_WAY)
    outs = []
    for _ in range(2):
        run_goal(corpus, path, "MayProceed(v1)", "text", 10.0)
        outs.append(capsys.readouterr().out)
    assert outs[0] == outs[1]


# ---- through the CLI (once `prove` is registered) -----------------------------------------------
PROVE_CMD = Path(__file__).resolve().parent.parent / "golsc_rules" / "cli" / "prove_cmd.py"


@pytest.mark.skipif(not PROVE_CMD.exists(), reason="golsc_rules/cli/prove_cmd.py not there yet")
def test_prove_facts_through_the_cli(tmp_path):
    path = scene_file(tmp_path, ALL_WAY)
    yes = run_cli("prove", "--facts", path, "MustYield(v1, v2)", "--format", "json")
    assert yes.code == 0, yes.output
    assert json.loads(yes.stdout)["proof"]["rule"] == "RW-012b"
    no = run_cli("prove", "--facts", path, "MayProceed(v1)")
    assert no.code == 1 and "not entailed" in no.stdout
    bad = run_cli("prove", "--facts", path, "MustYield(v1, v9)")
    assert bad.code == 2 and "E136" in bad.stderr and "Traceback" not in bad.output
