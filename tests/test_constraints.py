"""Integrity constraints of the vocabulary (`never A & B`, `constraint A -> B`): parsing, V219,
the check of scenes, test cases and rounds (E139), the Z3 checks that assume them, and the lint
codes of exceptions they make dead (R440) or that rules repeat (R441)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import VOCAB_TEXT, write_corpus
from typer.testing import CliRunner

from golsc_rules.cli.main import app
from golsc_rules.errors import Severity
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.rounds import parse_round
from golsc_rules.ir.scene import parse_scene
from golsc_rules.ir.vocabulary import build_vocabulary
from golsc_rules.lint.rules.r440_dead_exception import DeadException
from golsc_rules.lint.rules.r441_repeated_exception import RepeatedException
from golsc_rules.lint.runner import lint
from golsc_rules.logic.checks import vacuity
from golsc_rules.logic.conflicts import conflicts
from golsc_rules.logic.context import Context, Options
from golsc_rules.syntax.source import Source

# a stopped road user is not turning left; one in a vehicle's path is seen by it when reported
CONSTRAINTS = '''
constraint Stopped(x) -> ~TurningLeft(x)
never InPathOf(y, x) & Vehicle(x) & ~CanSee(x, y)
'''


def _vocab(tmp_path: Path, text: str):  # type: ignore[no-untyped-def]
    path = tmp_path / "t.vocab"
    path.write_text(VOCAB_TEXT + text, encoding="utf-8")
    return build_vocabulary([path])


def _block(rule_id: str, fol: str) -> str:
    return (f'rule {rule_id} "test rule"\n  handbook "Right-of-way and intersections > test"\n'
            f"  fol {fol}\n")


def _corpus(root: Path, rules: str, extra: str = CONSTRAINTS) -> Corpus:
    write_corpus(root, {"t.rules": rules}, VOCAB_TEXT + extra)
    corpus, diags = load_corpus([root])
    assert [d for d in diags if d.severity == Severity.ERROR] == []
    return corpus


# ---- syntax and IR ----------------------------------------------------------------------------
def test_never_and_constraint_parse_into_one_form_with_spans(tmp_path: Path) -> None:
    vocab, diags = _vocab(tmp_path, CONSTRAINTS)
    assert diags == []
    implied, never = vocab.constraints
    # `A -> ~B` is `never A & B`: the consequent is flipped
    assert str(implied) == "never Stopped(x) & TurningLeft(x)"
    assert str(never) == "never InPathOf(y, x) & Vehicle(x) & ~CanSee(x, y)"
    assert [x.negated for x in never.lits] == [False, False, True]
    assert never.variables == ("y", "x")
    assert implied.span is not None and (implied.span.line, implied.span.col) == \
        (VOCAB_TEXT.count("\n") + 2, 1)


@pytest.mark.parametrize(("line", "code", "words"), [
    ("never Stop(x) & Stopped(x)", "V219", "is an action"),
    ("never ~Vehicle(x) & Stopped(x)", "V219", "negates a sort"),
    ("never At(x, p) & At(y, q) & Stopped(x)", "V219", "4 variables"),
    ("never Vehicle(x) & Pedestrian(x)", "V219", "`disjoint`"),
    ("never Stoped(x) & TurningLeft(x)", "V201", "did you mean 'Stopped'"),
    ("constraint Stopped(x, y) -> TurningLeft(x)", "V202", "takes 1 arguments"),
])
def test_a_malformed_constraint_is_located(tmp_path: Path, line: str, code: str,
                                           words: str) -> None:
    vocab, diags = _vocab(tmp_path, "\n" + line + "\n")
    (d,) = diags
    assert d.code == code and words in d.message + d.help
    assert d.span is not None and d.span.line == VOCAB_TEXT.count("\n") + 2
    assert vocab.constraints == ()


# ---- scenes, test cases, rounds (E139) ---------------------------------------------------
def _text(facts: list[str]) -> str:
    return json.dumps({"entities": {"v1": "vehicle", "p1": "pedestrian"}, "facts": facts})


def _scene(vocab, facts: list[str]):  # type: ignore[no-untyped-def]
    return parse_scene(Source.of("s.json", _text(facts)), vocab)


def test_a_scene_that_breaks_a_constraint_gets_a_located_error(tmp_path: Path) -> None:
    vocab, _ = _vocab(tmp_path, CONSTRAINTS)
    scene, diags = _scene(vocab, ["InPathOf(p1, v1)", "~CanSee(v1, p1)"])
    assert scene is None
    (d,) = diags
    assert d.code == "E139" and d.severity == Severity.ERROR
    assert d.message.startswith("InPathOf(p1, v1), Vehicle(v1), ~CanSee(v1, p1) break the "
                                "constraint `never InPathOf(y, x) & Vehicle(x) & ~CanSee(x, y)`")
    at = _text(["InPathOf(p1, v1)", "~CanSee(v1, p1)"]).index('~CanSee') + 1  # the last fact
    assert d.span is not None and (d.span.line, d.span.col) == (1, at)
    # an unknown CanSee is not a report that it is false; the implication's form works too
    assert _scene(vocab, ["InPathOf(p1, v1)"])[0] is not None
    assert _scene(vocab, ["Stopped(v1)", "TurningLeft(v1)"])[1][0].code == "E139"
    assert _scene(vocab, ["Stopped(v1)", "~TurningLeft(v1)"])[0] is not None


def test_the_cli_exits_2_on_a_scene_that_breaks_a_constraint(tmp_path: Path) -> None:
    root = write_corpus(tmp_path / "c", {"t.rules": _block("TT-001", "forall x. Vehicle(x) & "
                                                             "Stopped(x) -> must Stop(x)")},
                        VOCAB_TEXT + CONSTRAINTS)
    scene = tmp_path / "s.json"
    scene.write_text(json.dumps({"entities": {"v1": "vehicle"},
                                 "facts": ["Stopped(v1)", "TurningLeft(v1)"]}), encoding="utf-8")
    result = CliRunner().invoke(app, ["closure", "--rules", str(root), "--facts", str(scene)])
    assert result.exit_code == 2
    assert "s.json:1:" in result.output and "E139" in result.output
    assert "help:" in result.output and "Traceback" not in result.output


def test_a_round_view_is_checked_and_a_split_pair_is_a_disagreement(tmp_path: Path) -> None:
    vocab, _ = _vocab(tmp_path, CONSTRAINTS)
    entities = {"v1": "vehicle", "v2": "vehicle"}
    one = {"entities": entities, "views": {"v1": ["Stopped(v2)", "TurningLeft(v2)"]}}
    rnd, diags = parse_round(Source.of("r.json", json.dumps(one)), vocab)
    assert rnd is None and [d.code for d in diags] == ["E139"]
    split = {"entities": entities, "views": {"v1": ["Stopped(v2)"], "v2": ["TurningLeft(v2)"]}}
    rnd, diags = parse_round(Source.of("r.json", json.dumps(split)), vocab)
    assert diags == [] and rnd is not None
    (d,) = rnd.disagreements
    assert (d.kind, [str(a) for a in d.atoms], d.sources) == \
        ("constraint", ["Stopped(v2)", "TurningLeft(v2)"], (("v1",), ("v2",)))


# ---- the Z3 checks assume the constraints -------------------------------------------------
# The two rules conflict only on a stopped vehicle that is turning left.
CLASH = (_block("TT-101", "forall x. Vehicle(x) & Stopped(x) -> must Stop(x)")
         + _block("TT-102", "forall x. Vehicle(x) & TurningLeft(x) -> must Proceed(x)"))


def test_a_conflict_that_needs_an_impossible_scene_is_no_conflict(tmp_path: Path) -> None:
    options = Options(timeout=20.0, bound=2)
    bare = conflicts(Context(_corpus(tmp_path / "a", CLASH, ""), options))
    assert bare.status == "failed" and bare.findings[0].rules == ("TT-101", "TT-102")
    result = conflicts(Context(_corpus(tmp_path / "b", CLASH), options))
    assert result.status == "passed" and result.findings == ()


def test_a_rule_whose_body_is_impossible_is_vacuous(tmp_path: Path) -> None:
    rules = _block("TT-201", "forall x, y. InPathOf(y, x) & Vehicle(x) & ~CanSee(x, y) "
                   "-> must Yield(x, y)")
    options = Options(timeout=20.0, bound=2)
    assert vacuity(Context(_corpus(tmp_path / "a", rules, ""), options)).findings == ()
    (f,) = vacuity(Context(_corpus(tmp_path / "b", rules), options)).findings
    assert f.code == "Z504" and f.rules == ("TT-201",)


# ---- R440 (dead exception), R441 (repeated exception) ------------------------------------------
def _lint(root: Path) -> list[tuple[str, int, str]]:
    return [(d.code, d.span.line if d.span else 0, d.message + " | " + d.help)
            for d in lint([root], select=["R44"]).diagnostics]


def test_r440_reports_a_disjunct_the_constraints_rule_out(tmp_path: Path) -> None:
    rules = _block("TT-301", "forall x. Vehicle(x) & Stopped(x) -> must Stop(x) "
                   "unless TurningLeft(x) | EmergencyMode(x)")
    (found,) = _lint(write_corpus(tmp_path / "a", {"t.rules": rules}, VOCAB_TEXT + CONSTRAINTS))
    code, line, text = found
    assert (code, line) == ("R440", 3)
    assert text.startswith("rule TT-301: the exception `TurningLeft(x)` cannot hold together "
                           "with the rule's body: `never Stopped(x) & TurningLeft(x)`")
    assert _lint(write_corpus(tmp_path / "b", {"t.rules": rules})) == []


def test_r441_reports_a_repeated_disjunct_with_a_hint(tmp_path: Path) -> None:
    higher = _block("TT-400", "forall x, y. Pedestrian(x) & Vehicle(y) & CanSee(x, y) "
                    "-> must Yield(x, y)")
    lower = "".join(_block(f"TT-40{i}", f"forall x, y. Vehicle(x) & {p}(y, x) -> must Yield(x, y) "
                           "unless CanSee(y, x) & Pedestrian(y)")
                    for i, p in ((1, "InPathOf"), (2, "PathsCross"), (3, "CanSee")))
    found = _lint(write_corpus(tmp_path / "a", {"t.rules": higher + lower}))
    assert [(c, line) for c, line, _ in found] == [("R441", 6)]
    assert "`CanSee(y, x) & Pedestrian(y)` of rule TT-401 is repeated in 2 other rules: " \
        "TT-402, TT-403" in found[0][2]
    assert "`priority TT-400 > (TT-401, TT-402, TT-403)`" in found[0][2]
    # the same clause in only two rules, or with no rule that states it, is not reported
    two = higher + lower[:lower.index('rule TT-403')]
    assert _lint(write_corpus(tmp_path / "b", {"t.rules": two})) == []
    assert _lint(write_corpus(tmp_path / "c", {"t.rules": lower})) == []


def test_the_corpus_has_no_dead_or_repeated_exception() -> None:
    corpus, _ = load_corpus()
    assert list(DeadException().check(corpus)) == []
    assert list(RepeatedException().check(corpus)) == []
    assert len(corpus.vocabulary.constraints) >= 7
