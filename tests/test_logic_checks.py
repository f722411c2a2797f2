"""The Z3 corpus checks on planted corpora with exact expected answers, the `prove` command and
`lint --deep` as subprocesses, and the bundled corpus under `prove --check all`."""

from __future__ import annotations

import json
from pathlib import Path

from conftest import run_cli, write_corpus

from golsc_rules.closure import compile_program
from golsc_rules.errors import Severity
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.scene import parse_scene
from golsc_rules.logic.checks import consistency, redundancy, run_checks, vacuity
from golsc_rules.logic.conflicts import conflicts
from golsc_rules.logic.context import Context, Options
from golsc_rules.logic.verdict import SZS
from golsc_rules.syntax.source import Source


def block(rule_id: str, fol: str, english: str | None = None) -> str:
    text = (f'rule {rule_id} "test rule"\n  handbook "Right-of-way and intersections > test"\n'
            f"  fol {fol}\n")
    return text + (f'  english "{english}"\n' if english else "")


def folder(tmp_path: Path, *blocks: str) -> Path:
    return write_corpus(tmp_path / "c", {"t.rules": "\n".join(blocks)})


def corpus_at(root: Path, tolerate: tuple[str, ...] = ()) -> Corpus:
    corpus, diags = load_corpus([root])
    assert [d for d in diags if d.severity == Severity.ERROR and d.code not in tolerate] == []
    return corpus


# ---- planted corpora ------------------------------------------------------------------------
STOP = block("TT-001", "forall x. Vehicle(x) -> must Stop(x)")
GO = block("TT-002", "forall x. Vehicle(x) -> must Proceed(x)")
OTHER = block("TT-003", "forall x. Vehicle(x) & TurningLeft(x) -> may Proceed(x)")


def test_an_inconsistent_set_gives_its_minimal_core(tmp_path):
    result = consistency(Context(corpus_at(folder(tmp_path, STOP, GO, OTHER))))
    assert result.status == "failed"
    (f,) = result.findings
    assert f.code == "Z501" and f.rules == ("TT-001", "TT-002")
    assert f.verdict.status is SZS.UNSATISFIABLE
    assert [s.line for s in f.spans] == [1, 5]
    assert dict(f.detail)["constraints"] == ["exclusive must Stop(x), must Proceed(x)"]


def test_consistency_reads_an_exception_classically(tmp_path):
    """`unless E` reads `~E`: a world where every vehicle is stopped escapes the clash."""
    go_unless = block("TT-002", "forall x. Vehicle(x) -> must Proceed(x) unless Stopped(x)")
    result = consistency(Context(corpus_at(folder(tmp_path, STOP, go_unless))))
    assert result.status == "passed"
    go_always = block("TT-002", "forall x. Vehicle(x) & (Stopped(x) | ~Stopped(x)) "
                      "-> must Proceed(x)")
    result = consistency(Context(corpus_at(folder(tmp_path / "b", STOP, go_always))))
    assert result.status == "passed"  # a fact nobody reports is neither true nor false


def test_a_consistent_set_passes(tmp_path):
    result = consistency(Context(corpus_at(folder(tmp_path, STOP, OTHER))))
    assert result.status == "passed" and result.findings == ()


YIELD = block("TT-010", "forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)")
BACK = block("TT-011", "forall x, y. Pedestrian(x) & Vehicle(y) & Stopped(y) & CanSee(x, y) "
             "-> must Yield(x, y)")


def test_a_planted_conflict_has_a_minimal_witness_that_the_closure_replays(tmp_path):
    corpus = corpus_at(folder(tmp_path, YIELD, BACK))
    result = conflicts(Context(corpus))
    (f,) = result.findings
    assert f.code == "Z502" and f.rules == ("TT-010", "TT-011")
    assert f.verdict.status is SZS.SATISFIABLE and f.verdict.bound == 4
    scene_json = f.witness.to_json()
    assert scene_json == {"entities": {"v1": "vehicle", "p1": "pedestrian"},
                          "facts": ["CanSee(p1, v1)", "InPathOf(p1, v1)", "Stopped(v1)"]}
    scene, diags = parse_scene(Source.of("w.json", json.dumps(scene_json)), corpus.vocabulary)
    assert diags == [] and scene is not None
    atoms = {str(a) for a in compile_program(corpus).closure(scene).atoms()}
    assert {"MustYield(v1, p1)", "MustYield(p1, v1)"} <= atoms
    assert dict(f.detail)["atoms"] == ["MustYield(v1, p1)", "MustYield(p1, v1)"]


def test_an_exception_removes_the_conflict(tmp_path):
    fixed = block("TT-010", "forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) "
                  "-> must Yield(x, y) unless Stopped(x)")
    result = conflicts(Context(corpus_at(folder(tmp_path, fixed, BACK))))
    assert result.status == "passed" and result.asked == 1
    assert "never fire together" in result.notes[0]


def test_must_and_must_not_conflict_is_built_in(tmp_path):
    no = block("TT-020", "forall x. Stopped(x) -> must not Stop(x)")
    result = conflicts(Context(corpus_at(folder(tmp_path, STOP, no))))
    (f,) = result.findings
    assert f.rules == ("TT-001", "TT-020")
    assert f.witness.to_json() == {"entities": {"v1": "vehicle"}, "facts": ["Stopped(v1)"]}


def test_a_redundant_rule_is_named_with_the_rule_that_covers_it(tmp_path):
    special = block("TT-012", "forall x, y. Vehicle(x) & TurningLeft(x) & Pedestrian(y) "
                    "& InPathOf(y, x) -> must Yield(x, y)")
    result = redundancy(Context(corpus_at(folder(tmp_path, YIELD, special))))
    (f,) = result.findings
    assert f.code == "Z503" and f.rules == ("TT-012", "TT-010")
    assert f.verdict.status is SZS.THEOREM and f.verdict.bound == 4


def test_a_rule_covered_by_two_rules_together_names_both(tmp_path):
    left = block("TT-013", "forall x, y. Vehicle(x) & TurningLeft(x) & InPathOf(y, x) "
                 "-> must Yield(x, y)")
    stopped = block("TT-014", "forall x, y. Vehicle(x) & Stopped(x) & InPathOf(y, x) "
                    "-> must Yield(x, y)")
    both = block("TT-015", "forall x, y. Vehicle(x) & (TurningLeft(x) | Stopped(x)) "
                 "& CanSee(x, y) & InPathOf(y, x) -> must Yield(x, y)")
    result = redundancy(Context(corpus_at(folder(tmp_path, left, stopped, both))))
    assert [(f.rules, dict(f.detail)["entailed_by"]) for f in result.findings] == \
        [(("TT-015", "TT-013", "TT-014"), ["TT-013", "TT-014"])]


def test_a_rule_kept_by_its_own_case_is_not_redundant(tmp_path):
    other = block("TT-012", "forall x, y. Vehicle(x) & TurningLeft(x) & InPathOf(y, x) "
                  "-> must Yield(x, y)")
    assert redundancy(Context(corpus_at(folder(tmp_path, YIELD, other)))).status == "passed"


def test_a_vacuous_rule_is_found_with_an_unbounded_verdict(tmp_path):
    never = block("TT-030", "forall x. Stopped(x) & ~Stopped(x) -> must Stop(x)")
    result = vacuity(Context(corpus_at(folder(tmp_path, never, OTHER))))
    (f,) = result.findings
    assert f.rules == ("TT-030",) and "premises never hold together" in f.message
    assert f.verdict.status is SZS.UNSATISFIABLE and f.verdict.bound is None


def test_a_rule_whose_exception_always_holds_is_vacuous(tmp_path):
    never = block("TT-031", "forall x. Stopped(x) -> must Stop(x) unless Stopped(x)")
    result = vacuity(Context(corpus_at(folder(tmp_path, never, OTHER))))
    (f,) = result.findings
    assert f.code == "Z504" and f.rules == ("TT-031",)
    assert "exception holds whenever its premises do" in f.message
    assert f.verdict.status is SZS.UNSATISFIABLE and f.verdict.bound == 4


def test_a_derived_premise_nobody_concludes_makes_a_rule_vacuous(tmp_path):
    never = block("TT-032", "forall x. must Overtake(x, x) & Stopped(x) -> must Stop(x)")
    result = vacuity(Context(corpus_at(folder(tmp_path, never, OTHER))))
    assert [f.rules for f in result.findings] == [("TT-032",)]
    assert "premises never hold together" in result.findings[0].message


def test_an_english_fol_mismatch_is_found(tmp_path):
    bad = block("TT-040", "forall x, y. Vehicle(x) & InPathOf(y, x) -> must Yield(x, y)",
                "If x is a vehicle and y can see x, then x must yield to y.")
    report = run_checks(corpus_at(folder(tmp_path, bad), tolerate=("R406",)), ("equivalence",))
    (f,) = report.results[0].findings
    assert f.code == "Z505" and f.rules == ("TT-040",)
    assert f.verdict.status is SZS.COUNTER_SATISFIABLE


def test_forms_in_another_order_are_equivalent(tmp_path):
    swapped = block("TT-041", "forall x, y. InPathOf(y, x) & Vehicle(x) -> must Yield(x, y)",
                    "If x is a vehicle and y is in the path of x, then x must yield to y.")
    report = run_checks(corpus_at(folder(tmp_path, swapped), tolerate=("R406",)),
                        ("equivalence",))
    assert report.results[0].status == "passed" and report.results[0].asked == 1


def test_a_resource_limit_gives_unknown_never_passed(tmp_path):
    corpus = corpus_at(folder(tmp_path, YIELD, BACK, STOP))
    report = run_checks(corpus, ("consistency", "conflicts", "vacuity"),
                        Options(timeout=10, rlimit=1))
    for result in report.results:
        assert result.status == "unknown", result.check
        assert result.findings == ()
        assert all(u.code == "Z506" and u.verdict.status in (SZS.TIMEOUT, SZS.GAVE_UP)
                   for u in result.unknown)
    assert not report.passed


# ---- the command and lint --deep ------------------------------------------------------------
def test_prove_exit_codes_and_json(tmp_path):
    root = folder(tmp_path, YIELD, BACK)
    r = run_cli("prove", "--rules", root, "--check", "conflicts", "--format", "json")
    assert r.code == 1, r.output
    data = json.loads(r.stdout)
    (check,) = data["checks"]
    assert check["status"] == "failed" and check["findings"][0]["code"] == "Z502"
    assert check["findings"][0]["witness"]["entities"] == {"v1": "vehicle", "p1": "pedestrian"}
    assert check["findings"][0]["verdict"]["szs"] == "Satisfiable"
    clean = write_corpus(tmp_path / "clean", {"t.rules": OTHER})
    ok = run_cli("prove", "--rules", clean)
    assert ok.code == 0, ok.output
    assert "passed" in ok.stdout.splitlines()[-1]
    assert run_cli("prove", "--rules", clean, "--check", "nothing").code == 2
    assert run_cli("prove", "--rules", tmp_path / "missing").code == 2


def test_prove_reports_unknown_with_a_tiny_timeout_as_a_failure():
    r = run_cli("prove", "--check", "consistency", "--timeout", "0.001")
    assert r.code == 1, r.output
    assert r.stdout.splitlines()[-1].endswith(" rules: unknown")
    assert "Z506" in r.stdout and "Timeout" in r.stdout


def test_prove_facts_without_the_goal_module_is_a_usage_error(tmp_path, monkeypatch):
    import importlib.util

    from typer.testing import CliRunner

    from golsc_rules.cli.main import app

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None
                        if name == "golsc_rules.cli.prove_goal" else real(name, *a))
    scene = tmp_path / "scene.json"
    scene.write_text('{"entities": {"v1": "vehicle"}, "facts": []}', encoding="utf-8")
    result = CliRunner().invoke(app, ["prove", "--facts", str(scene), "MustStop(v1)"])
    assert result.exit_code == 2
    assert "golsc_rules.cli.prove_goal is missing" in result.output


def test_lint_deep_shows_z50x_codes(tmp_path):
    root = folder(tmp_path, YIELD, BACK, STOP, GO)
    r = run_cli("lint", "--deep", root, "--format", "json")
    assert r.code == 1, r.output
    codes = sorted({d["code"] for d in json.loads(r.stdout) if d["code"].startswith("Z")})
    assert codes == ["Z501", "Z502"]
    plain = run_cli("lint", root, "--format", "json")
    assert not any(d["code"].startswith("Z") for d in json.loads(plain.stdout))


def test_the_bundled_corpus_passes_every_check():
    r = run_cli("prove", "--check", "all", "--format", "json", timeout=120)
    data = json.loads(r.stdout)
    failed = {c["check"]: [f["message"] for f in c["findings"] + c["unknown"]][:5]
              for c in data["checks"] if c["status"] != "passed"}
    assert failed == {} and r.code == 0
    assert data["passed"] is True and data["rules"] == len(load_corpus()[0].rules)
    checks = {c["check"]: c for c in data["checks"]}
    assert list(checks) == ["consistency", "conflicts", "redundancy", "vacuity", "equivalence"]
    assert checks["conflicts"]["asked"] > 500  # every pair with exclusive conclusions
    assert "scene of up to 4 entities" in checks["conflicts"]["notes"][0]


def test_lint_deep_on_the_bundled_corpus_is_clean():
    r = run_cli("lint", "--deep", timeout=120)
    assert r.code == 0, r.output[-2000:]


def test_a_narrower_restatement_from_another_section_is_a_note(tmp_path):
    special = block("TT-012", "forall x, y. Vehicle(x) & TurningLeft(x) & Pedestrian(y) "
                    "& InPathOf(y, x) -> must Yield(x, y)").replace(
                        "Right-of-way and intersections > test",
                        "Pedestrians and crosswalks > turning")
    result = redundancy(Context(corpus_at(folder(tmp_path, YIELD, special))))
    assert result.status == "passed"
    note = ("TT-012 restates TT-010 in a narrower case of another handbook section (kept for "
            "its citation; not a finding)")
    assert result.notes == (note,)


def test_the_witness_replays_through_the_closure_command(tmp_path):
    root = folder(tmp_path, YIELD, BACK)
    r = run_cli("prove", "--rules", root, "--check", "conflicts", "--format", "json")
    witness = json.loads(r.stdout)["checks"][0]["findings"][0]["witness"]
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(witness), encoding="utf-8")
    replay = run_cli("closure", "--rules", root, "--facts", scene, "--format", "json")
    assert replay.code == 0, replay.output
    atoms = {d["atom"]: d["rule"] for d in json.loads(replay.stdout)}
    assert atoms == {"MustYield(v1, p1)": "TT-010", "MustYield(p1, v1)": "TT-011"}


def test_the_report_is_the_same_run_after_run_but_for_timings(tmp_path):
    root = folder(tmp_path, YIELD, BACK, STOP, GO)

    def strip(data):
        if isinstance(data, dict):
            return {k: strip(v) for k, v in data.items() if k != "seconds"}
        return [strip(v) for v in data] if isinstance(data, list) else data

    runs = [json.loads(run_cli("prove", "--rules", root, "--format", "json").stdout)
            for _ in range(2)]
    assert strip(runs[0]) == strip(runs[1])
    texts = [run_cli("prove", "--rules", root).stdout for _ in range(2)]
    assert texts[0] == texts[1]  # the text report has no timings: byte for byte


def test_random_closures_of_the_bundled_corpus_break_no_conclusion_constraint():
    """The closure engine agrees with the conflicts check: on random scenes that plant rule
    bodies, no closure holds two atoms a conclusion constraint excludes."""
    import itertools
    import random

    from golsc_rules.closure.generate import random_scene
    from golsc_rules.ir.program import lower
    from golsc_rules.logic.theory import conclusion_exclusions, derived_heads

    corpus = load_corpus()[0]
    program = lower(corpus.rules, corpus.vocabulary)
    constraints = conclusion_exclusions(corpus.vocabulary, derived_heads(program))
    engine = compile_program(corpus)
    rng = random.Random(7)
    for _ in range(600):
        scene = random_scene(corpus.vocabulary, program, rng, rng.randint(2, 4),
                             facts_per_entity=4, plant=0.9)
        atoms = {str(a) for a in engine.closure(scene).atoms()}
        names = [n for n, _ in scene.entities]
        for c in constraints:
            variables = list(dict.fromkeys(c.left.args + c.right.args))
            for values in itertools.product(names, repeat=len(variables)):
                env = dict(zip(variables, values))
                left = f"{c.left_name}({', '.join(env[a] for a in c.left.args)})"
                right = f"{c.right_name}({', '.join(env[a] for a in c.right.args)})"
                assert left == right or not (left in atoms and right in atoms), (scene, c)
