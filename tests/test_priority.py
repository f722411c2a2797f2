"""Priorities between rules (`priority A > B > (C, D)`): syntax, formatter, lint codes R420-R422,
and the one semantics every back end shares (docs/semantics.md): where a higher rule fires, a
lower rule's conclusion exclusive with the higher one's, for the same road users, is defeated."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from golsc_rules.cli.main import app
from golsc_rules.closure import compile_program
from golsc_rules.errors import GolscError
from golsc_rules.export import asp
from golsc_rules.fmt import format_source
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.formula import Modality
from golsc_rules.ir.program import lower
from golsc_rules.ir.scene import parse_scene
from golsc_rules.lint.runner import lint
from golsc_rules.logic.checks import run_checks
from golsc_rules.logic.context import Options
from golsc_rules.logic.entail import entail
from golsc_rules.syntax.fol import parse_rules_file
from golsc_rules.syntax.source import Source

# Two rules that conflict without an order: a vehicle yields to a pedestrian in its path, a
# pedestrian outside a crosswalk yields to close traffic (the planted corpus of these tests).
RULES = '''\
rule GT-101 "A vehicle yields to a pedestrian in its path"
  handbook "Right-of-way and intersections > General"
  source "H24"
  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)
        unless EmergencyMode(x)

rule GT-102 "A pedestrian outside a crosswalk yields to close traffic"
  handbook "Right-of-way and intersections > General"
  source "H24"
  fol forall x, y. Pedestrian(x) & ~InCrosswalk(x) & Vehicle(y) & Hazard(y, x)
        -> must Yield(x, y)
'''
ORDER = "\npriority GT-101 > GT-102\n"
CLASH = {"entities": {"v1": "vehicle", "p1": "pedestrian"},
         "facts": ["InPathOf(p1, v1)", "~InCrosswalk(p1)", "Hazard(v1, p1)"]}


def _corpus(tmp_path: Path, text: str) -> Corpus:
    path = tmp_path / "gt.rules"
    path.write_text(text, encoding="utf-8")
    corpus, diags = load_corpus([path])
    assert not [d for d in diags if d.severity.value == "error"], diags
    return corpus


def _scene(corpus: Corpus, data: dict[str, object]):  # type: ignore[no-untyped-def]
    scene, diags = parse_scene(Source.of("scene.json", json.dumps(data)), corpus.vocabulary)
    assert scene is not None, diags
    return scene


@pytest.fixture
def ordered(tmp_path: Path) -> Corpus:
    return _corpus(tmp_path, RULES + ORDER)


# ---- syntax and IR ----------------------------------------------------------------------------
def test_declarations_parse_with_groups_notes_and_spans() -> None:
    text = RULES + '\npriority GT-101 > (GT-102, GT-103) > GT-104\n  note "why"\n' \
        "priority GT-105 > GT-101\n"
    tree = parse_rules_file(Source.of("f.rules", text))
    first, second = tree.priorities
    assert first.groups == (("GT-101",), ("GT-102", "GT-103"), ("GT-104",))
    assert first.note is not None and first.note.value == "why"
    assert second.ids == ("GT-105", "GT-101") and second.note is None
    (rid, span), = first.chain[0]
    assert (rid, span.line, span.col) == ("GT-101", 13, 10)


def test_a_declaration_needs_two_rules() -> None:
    with pytest.raises(GolscError) as exc:
        parse_rules_file(Source.of("f.rules", RULES + "priority GT-101\n"))
    (d,) = exc.value.diagnostics
    assert d.code == "E100" and "'>'" in d.help


def test_the_relation_is_the_transitive_closure_over_groups(ordered: Corpus, tmp_path: Path
                                                           ) -> None:
    assert ordered.priorities.pairs == {("GT-101", "GT-102")}
    text = RULES.replace("GT-102", "GT-103") + RULES.replace("GT-101", "GT-104").replace(
        "GT-102", "GT-105") + "priority GT-104 > (GT-101, GT-105)\npriority GT-101 > GT-103\n"
    corpus = _corpus(tmp_path, text)
    assert corpus.priorities.pairs == {("GT-104", "GT-101"), ("GT-104", "GT-105"),
                                       ("GT-101", "GT-103"), ("GT-104", "GT-103")}


def test_a_file_of_declarations_only_is_not_empty(tmp_path: Path) -> None:
    (tmp_path / "a.rules").write_text(RULES, encoding="utf-8")
    (tmp_path / "order.rules").write_text(ORDER, encoding="utf-8")
    corpus, diags = load_corpus([tmp_path])
    assert not diags and corpus.priorities.pairs == {("GT-101", "GT-102")}


# ---- the formatter --------------------------------------------------------------------------
def test_fmt_keeps_declarations_notes_and_comments_and_is_idempotent() -> None:
    long = " > ".join(f"GT-1{i:02d}" for i in range(1, 16))
    text = (RULES + "priority   GT-101 >GT-102  # why\n  note \"the statute\"\n"
            f"priority GT-103 > (GT-104,GT-105)\npriority {long}\n")
    once = format_source(Source.of("f.rules", text))
    # a trailing comment stays on its line (issue 9)
    assert "priority GT-101 > GT-102  # why\n  note \"the statute\"\n" in once
    assert "priority GT-103 > (GT-104, GT-105)\n" in once
    assert "# why" in once and all(len(line) <= 96 for line in once.splitlines())
    assert format_source(Source.of("f.rules", once)) == once
    tree = parse_rules_file(Source.of("f.rules", once))
    assert [p.groups for p in tree.priorities] == [
        (("GT-101",), ("GT-102",)), (("GT-103",), ("GT-104", "GT-105")),
        tuple((f"GT-1{i:02d}",) for i in range(1, 16))]


# ---- lint ---------------------------------------------------------------------------------------
def _lint(tmp_path: Path, text: str) -> list[tuple[str, str, int, str]]:
    path = tmp_path / "gt.rules"
    path.write_text(text, encoding="utf-8")
    result = lint([path], select=["R42"])
    return [(d.code, d.severity.value, d.span.line if d.span else 0, d.message + " | " + d.help)
            for d in result.diagnostics]


def test_r420_unknown_rule_is_located_with_a_suggestion(tmp_path: Path) -> None:
    (found,) = _lint(tmp_path, RULES + "\npriority GT-101 > GT-120\n")
    code, severity, line, text = found
    assert (code, severity, line) == ("R420", "error", 13)
    assert "GT-120" in text and "did you mean GT-102?" in text


def test_r421_names_the_cycle(tmp_path: Path) -> None:
    text = RULES + RULES.replace("GT-101", "GT-103").replace("GT-102", "GT-104") + \
        "\npriority GT-101 > GT-102 > GT-103\npriority GT-103 > GT-101\n"
    (found,) = _lint(tmp_path, text)
    assert found[:3] == ("R421", "error", 25)
    assert "GT-101 > GT-102 > GT-103 > GT-101" in found[3]


def test_r421_cyclic_corpus_is_unusable_outside_lint(tmp_path: Path) -> None:
    path = tmp_path / "gt.rules"
    path.write_text(RULES + ORDER + "priority GT-102 > GT-101\n", encoding="utf-8")
    result = CliRunner().invoke(app, ["closure", "--rules", str(path), "--facts",
                                      str(tmp_path / "none.json")])
    assert result.exit_code == 2 and "R421" in result.output


def test_r422_warns_on_a_priority_between_unrelated_conclusions(tmp_path: Path) -> None:
    scan = ('rule GT-103 "Scan when stopped"\n  handbook "Right-of-way and intersections > '
            'General"\n  source "H24"\n  fol forall x. Stopped(x) -> must Scan(x)\n')
    assert _lint(tmp_path, RULES + ORDER) == []
    found = _lint(tmp_path, RULES + scan + "\npriority GT-101 > GT-102 > GT-103\n")
    assert [(c, s) for c, s, _, _ in found] == [("R422", "warning")]
    assert found[0][3].startswith("GT-103 in `priority GT-101 > GT-102 > GT-103` does nothing")
    found = _lint(tmp_path, RULES + scan + "\npriority GT-103 > GT-101\n")
    assert found[0][0] == "R422" and "`priority GT-103 > GT-101` does nothing" in found[0][3]


# ---- the lowering and the closure ----------------------------------------------------------------
def test_lowering_adds_one_defeat_per_exclusive_head_pair(ordered: Corpus) -> None:
    program = lower(ordered.rules, ordered.vocabulary, ordered.priorities.pairs)
    (aux,) = [a for a in program.auxiliaries if a.defeater is not None]
    assert (aux.name, aux.rule_id, aux.defeater) == ("_unless_GT_102_by_GT_101_1", "GT-102",
                                                     "GT-101")
    low = [c for c in program.clauses if c.rule_id == "GT-102" and not c.head.hidden]
    assert all(any(b.naf and b.pred == aux.name for b in c.body) for c in low)
    # the defeat reads the higher rule's own exception: a stratum above it
    assert program.stratum_of(aux.name) < program.stratum_of("MustYield")
    unordered = lower(ordered.rules, ordered.vocabulary)
    assert not any(a.defeater for a in unordered.auxiliaries)


def test_closure_defeats_the_lower_conclusion_only_where_the_higher_rule_fires(
        ordered: Corpus) -> None:
    engine = compile_program(ordered)
    closure = engine.closure(_scene(ordered, CLASH))
    assert [str(a) for a in closure.atoms()] == ["MustYield(v1, p1)"]
    (d,) = closure.defeats()
    assert (str(d.atom), d.rule_id, d.by, str(d.conclusion)) == (
        "MustYield(p1, v1)", "GT-102", "GT-101", "MustYield(v1, p1)")
    # the higher rule's exception holds: it does not fire, so it defeats nothing
    siren = {**CLASH, "facts": [*CLASH["facts"], "EmergencyMode(v1)"]}  # type: ignore[list-item]
    closure = engine.closure(_scene(ordered, siren))
    assert [str(a) for a in closure.atoms()] == ["MustYield(p1, v1)"]
    assert closure.defeats() == ()
    (absent,) = closure.derivation("MustYield(p1, v1)").absent  # type: ignore[union-attr]
    assert engine.exception_text(absent) == \
        "GT-101 concludes MustYield(v1, p1) (priority GT-101 > GT-102)"


def test_closure_command_says_which_rule_defeated_which(ordered: Corpus, tmp_path: Path
                                                       ) -> None:
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(CLASH), encoding="utf-8")
    result = CliRunner().invoke(app, ["closure", "--rules", str(tmp_path / "gt.rules"),
                                      "--facts", str(scene)])
    assert result.exit_code == 0, result.output
    assert ("not derived: MustYield(p1, v1) by GT-102: defeated by GT-101, which concludes "
            "MustYield(v1, p1) (priority GT-101 > GT-102)") in result.output


clingo = pytest.importorskip("clingo")


def _clingo(text: str, names: asp.AspNames) -> list[tuple[str, tuple[str, ...]]]:
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], text)
    ctl.ground([("base", [])])
    models: list[list[tuple[str, tuple[str, ...]]]] = []
    ctl.solve(on_model=lambda m: models.append(sorted(
        (names.from_asp[s.name], tuple(a.name for a in s.arguments))
        for s in m.symbols(shown=True))))
    assert len(models) == 1, "a stratified program has one answer set"
    return models[0]


def test_closure_equals_clingo_with_priorities(ordered: Corpus) -> None:
    engine = compile_program(ordered)
    names = asp.names(engine.program, list(ordered.vocabulary.predicates))
    text = asp.program_text(engine.program, names)
    variants = [CLASH["facts"], [*CLASH["facts"], "EmergencyMode(v1)"],  # type: ignore[list-item]
                ["InPathOf(p1, v1)"], ["~InCrosswalk(p1)", "Hazard(v1, p1)"]]
    for facts in variants:
        scene = _scene(ordered, {**CLASH, "facts": facts})
        ours = [(a.pred, a.args) for a in engine.closure(scene).atoms()]
        assert ours == _clingo(text + asp.facts_text(scene, names), names), facts


def test_a_priority_through_a_conclusion_is_not_stratified(tmp_path: Path) -> None:
    # GT-103 fires on a conclusion GT-102 draws: defeating GT-102 where GT-103 fires loops
    text = RULES + '''
rule GT-103 "Whoever is yielded to yields back"
  handbook "Right-of-way and intersections > General"
  source "H24"
  fol forall x, y. Vehicle(x) & must Yield(y, x) -> must Yield(x, y)
'''
    corpus = _corpus(tmp_path, text + "priority GT-103 > GT-102\n")
    with pytest.raises(GolscError) as exc:
        lower(corpus.rules, corpus.vocabulary, corpus.priorities.pairs)
    (d,) = exc.value.diagnostics
    assert d.code == "R414" and "priority GT-103 > GT-102 is not stratified" in d.message


# ---- Z3: conflicts and proofs -----------------------------------------------------------------
def _yield(a: str, b: str) -> GroundLiteral:
    return GroundLiteral(F.Atom("Yield", (a, b)), modality=Modality.MUST)


def test_conflict_check_reports_the_resolved_pair_apart(tmp_path: Path) -> None:
    options = Options(timeout=20.0, bound=2)
    bare = run_checks(_corpus(tmp_path, RULES), ("conflicts",), options).results[0]
    assert bare.status == "failed" and bare.findings[0].rules == ("GT-101", "GT-102")
    assert bare.resolved == ()
    result = run_checks(_corpus(tmp_path, RULES + ORDER), ("conflicts",), options).results[0]
    assert result.passed and result.findings == ()
    assert [str(r) for r in result.resolved] == \
        ["GT-101 > GT-102: exclusive must Yield(x, y), must Yield(y, x)"]
    assert "1 fires together and a priority resolves it" in result.notes[0]
    assert result.to_json()["resolved"] == [{"higher": "GT-101", "lower": "GT-102",
                                             "constraint": "exclusive must Yield(x, y), must "
                                             "Yield(y, x)"}]


def test_entailment_explains_the_defeat_and_agrees_with_the_closure(ordered: Corpus) -> None:
    program = lower(ordered.rules, ordered.vocabulary, ordered.priorities.pairs)
    scene = _scene(ordered, CLASH)
    lost = entail(ordered.vocabulary, program, scene, _yield("p1", "v1"))
    assert not lost.entailed
    (why,) = [a for a in lost.attempts if a.rule_id == "GT-102"]
    assert why.defeated_by == ("GT-101 concludes MustYield(v1, p1) (priority GT-101 > GT-102)",)
    assert why.reason().startswith("defeated: GT-101 concludes")
    won = entail(ordered.vocabulary, program, scene, _yield("v1", "p1"))
    assert won.entailed and won.proof is not None and won.proof.rule_id == "GT-101"


def test_prove_goal_command_names_the_defeating_rule(tmp_path: Path, ordered: Corpus) -> None:
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps(CLASH), encoding="utf-8")
    result = CliRunner().invoke(app, ["prove", "--rules", str(tmp_path / "gt.rules"),
                                      "--facts", str(scene), "MustYield(p1, v1)"])
    assert result.exit_code == 1
    assert ("GT-102 (x = p1, y = v1): defeated: GT-101 concludes MustYield(v1, p1) "
            "(priority GT-101 > GT-102)") in result.output


def test_smtlib_and_tptp_exports_carry_the_defeat(ordered: Corpus) -> None:
    from golsc_rules.export import export_smtlib, export_tptp  # noqa: PLC0415

    for text in (export_smtlib(ordered), export_tptp(ordered)):
        assert "_unless_GT_102_by_GT_101_1" in text.replace("|", "")


def test_export_command_writes_the_defeat_for_clingo(tmp_path: Path, ordered: Corpus) -> None:
    result = CliRunner().invoke(app, ["export", "--to", "asp", "--rules",
                                      str(tmp_path / "gt.rules")])
    assert result.exit_code == 0, result.output
    assert "not _unless_gt_102_by_gt_101_1(X,Y)" in result.output
