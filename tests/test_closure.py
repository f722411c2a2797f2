"""The closure engine on planted corpora with exact expected closures, incremental extension,
and the `closure` / `export` commands."""

from __future__ import annotations

import hashlib
import json
import random
from pathlib import Path

import pytest
from conftest import VOCAB_TEXT, block, run_cli, write_corpus

from golsc_rules.closure import compile_program
from golsc_rules.closure.generate import random_scene, workload_rules, workload_vocabulary
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Kind, Lit, auxiliary_name
from golsc_rules.ir.rules import Citation, Rule, RuleLogic
from golsc_rules.ir.scene import Scene, parse_scene
from golsc_rules.syntax.source import Source


def scene(corpus: Corpus, entities: dict[str, str], facts: list[str]) -> Scene:
    text = json.dumps({"entities": entities, "facts": facts})
    s, diags = parse_scene(Source.of("scene.json", text), corpus.vocabulary)
    assert diags == [] and s is not None
    return s


def derived(corpus: Corpus, entities: dict[str, str], facts: list[str]) -> list[str]:
    return [str(a) for a in compile_program(corpus).closure(scene(corpus, entities, facts)).atoms()]


V1P1 = {"v1": "vehicle", "p1": "pedestrian"}


# ---- planted corpora --------------------------------------------------------------------------
def test_explicit_negation_needs_a_reported_false_fact(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x)"))
    assert derived(c, V1P1, ["PathsCross(v1, p1)"]) == []  # unknown is not false
    assert derived(c, V1P1, ["PathsCross(v1, p1)", "CanSee(v1, p1)"]) == []
    assert derived(c, V1P1, ["PathsCross(v1, p1)", "~CanSee(v1, p1)"]) == ["MustStop(v1)"]
    cl = compile_program(c).closure(scene(c, V1P1, ["PathsCross(v1, p1)", "~CanSee(v1, p1)"]))
    d = cl.derivation("MustStop(v1)")
    assert d is not None and d.rule_id == "TT-001" and d.absent == ()
    assert [str(p) for p in d.premises] == ["PathsCross(v1, p1)", "~CanSee(v1, p1)"]
    assert d.premises[1].kind is Kind.REPORTED_FALSE


def test_an_exception_blocks_its_conclusion(corpus_of):
    c = corpus_of(("TT-001", ("forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x) "
                   "unless EmergencyVehicle(x) & EmergencyMode(x)")))
    ents = {"e1": "emergency_vehicle", "v1": "vehicle", "p1": "pedestrian"}
    base = ["PathsCross(e1, p1)", "~CanSee(e1, p1)", "PathsCross(v1, p1)", "~CanSee(v1, p1)"]
    assert derived(c, ents, base) == ["MustStop(e1)", "MustStop(v1)"]
    assert derived(c, ents, base + ["EmergencyMode(e1)"]) == ["MustStop(v1)"]
    assert derived(c, ents, base + ["EmergencyMode(v1)"]) == ["MustStop(e1)", "MustStop(v1)"]
    engine = compile_program(c)
    d = engine.closure(scene(c, ents, base)).derivation("MustStop(e1)")
    aux = auxiliary_name("TT-001", 1)
    assert d is not None and d.absent == (Lit(aux, ("e1",), Kind.DERIVED, True),)
    assert engine.exception_text(d.absent[0]) == "EmergencyVehicle(e1) & EmergencyMode(e1)"
    hidden = engine.closure(scene(c, ents, base + ["EmergencyMode(e1)"])).atoms(hidden=True)
    assert [str(a) for a in hidden] == ["MustStop(v1)", f"{aux}(e1)"]


def test_exceptions_over_conclusions_across_strata(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) -> must Yield(x, y)"),
                  ("TT-002", ("forall x. Stopped(x) -> may Proceed(x) "
                   "unless (exists y. must Yield(x, y))")),
                  ("TT-003", "forall x, y. may Proceed(x) & PathsCross(x, y) -> should Yield(x, y)"))
    ents = {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian"}
    facts = ["Stopped(v1)", "Stopped(v2)", "InPathOf(p1, v1)", "PathsCross(v1, p1)",
             "PathsCross(v2, p1)"]
    assert derived(c, ents, facts) == ["MayProceed(v2)", "MustYield(v1, p1)", "ShouldYield(v2, p1)"]
    cl = compile_program(c).closure(scene(c, ents, facts))
    d = cl.derivation("ShouldYield(v2, p1)")
    assert d is not None and [str(p) for p in d.premises] == ["MayProceed(v2)", "PathsCross(v2, p1)"]
    assert d.premises[0].kind is Kind.DERIVED


def test_disjunctive_and_existential_bodies(corpus_of):
    c = corpus_of(("TT-001", ("forall x. Stopped(x) & (TurningLeft(x) | (exists y. InPathOf(y, x)))"
                   " -> must Stop(x)")))
    ents = {"v1": "vehicle", "v2": "vehicle", "v3": "vehicle", "p1": "pedestrian"}
    facts = ["Stopped(v1)", "TurningLeft(v1)", "Stopped(v2)", "InPathOf(p1, v2)",
             "InPathOf(p1, v3)", "TurningLeft(p1)"]
    assert derived(c, ents, facts) == ["MustStop(v1)", "MustStop(v2)"]


def test_shadowed_exists_is_a_new_variable(corpus_of):
    c = corpus_of(("TT-001", ("forall x, y. PathsCross(x, y) -> must Yield(x, y) "
                   "unless (exists y. InPathOf(y, x) & Stopped(y))")))
    ents = {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian"}
    # the inner y is p1, not the outer v2: the exception holds
    assert derived(c, ents, ["PathsCross(v1, v2)", "InPathOf(p1, v1)", "Stopped(p1)"]) == []
    assert derived(c, ents, ["PathsCross(v1, v2)", "InPathOf(p1, v1)", "Stopped(v2)"]) == [
        "MustYield(v1, v2)"]
    engine = compile_program(c)
    d = engine.closure(scene(c, ents, ["PathsCross(v1, v2)"])).derivation("MustYield(v1, v2)")
    assert d is not None
    assert engine.exception_text(d.absent[0]) == "exists y_1. (InPathOf(y_1, v1) & Stopped(y_1))"


def test_derivations_are_deterministic_and_sorted(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) | PathsCross(x, y) -> must Yield(x, y)"))
    ents = {f"v{i}": "vehicle" for i in range(6)}
    facts = [f"InPathOf(v{i}, v{j})" for i in range(6) for j in range(6) if i != j] + \
        [f"PathsCross(v{i}, v{(i + 1) % 6})" for i in range(6)]
    runs = [compile_program(c).closure(scene(c, ents, facts)).derivations() for _ in range(2)]
    assert runs[0] == runs[1]
    atoms = [d.atom for d in runs[0]]
    assert atoms == sorted(atoms, key=lambda a: (a.pred, a.args)) and len(atoms) == 30


# ---- recursion and incremental extension -------------------------------------------------------
def _transitive() -> list[Rule]:
    must = F.Modality.MUST
    base = RuleLogic(("x", "y"), F.Atom("Edge", ("x", "y")),
                     (F.Modal(must, F.Atom("Reach", ("x", "y"))),))
    step = RuleLogic(("x", "y"), F.Exists("z", F.And((
        F.Modal(must, F.Atom("Reach", ("x", "z"))), F.Modal(must, F.Atom("Reach", ("z", "y")))))),
        (F.Modal(must, F.Atom("Reach", ("x", "y"))),))
    cite = Citation("test")
    return [Rule("TC-001", "edge", cite, base, (("x", "n"), ("y", "n"))),
            Rule("TC-002", "chain", cite, step, (("x", "n"), ("y", "n")))]


def edges(pairs: list[tuple[int, int]]) -> list[GroundLiteral]:
    return [GroundLiteral(F.Atom("Edge", (f"n{a}", f"n{b}"))) for a, b in pairs]


def test_positive_recursion_reaches_its_fixed_point():
    engine = compile_program(_transitive())
    cl = engine.closure(edges([(i, i + 1) for i in range(7)]))
    assert len(cl) == 28 and "MustReach(n0, n7)" in cl and "MustReach(n7, n0)" not in cl
    d = cl.derivation("MustReach(n0, n7)")
    assert d is not None and d.rule_id == "TC-002"


def test_long_chains_need_no_deep_recursion():
    must = F.Modality.MUST
    rules = [Rule("CH-001", "start", Citation("t"), RuleLogic(("x",), F.Atom("Start", ("x",)),
                  (F.Modal(must, F.Atom("Go", ("x",))),)), (("x", "n"),)),
             Rule("CH-002", "next", Citation("t"), RuleLogic(("x", "y"), F.And((
                 F.Modal(must, F.Atom("Go", ("x",))), F.Atom("Next", ("x", "y")))),
                 (F.Modal(must, F.Atom("Go", ("y",))),)), (("x", "n"), ("y", "n")))]
    n = 5000
    facts = [GroundLiteral(F.Atom("Start", ("n0",)))] + \
        [GroundLiteral(F.Atom("Next", (f"n{i}", f"n{i + 1}"))) for i in range(n)]
    cl = compile_program(rules).closure(facts)
    assert len(cl) == n + 1 and f"MustGo(n{n})" in cl


def test_extend_from_new_atoms_equals_the_full_closure():
    engine = compile_program(_transitive())
    pairs = [(i, i + 1) for i in range(6)] + [(9, 0), (4, 8)]
    before = engine.closure(edges(pairs[:3]))
    after = engine.extend(before, edges(pairs[3:]))
    assert not after.recomputed
    assert after.atoms() == engine.closure(edges(pairs)).atoms()
    assert len(before) == 6  # the closure extended is unchanged


def test_extend_recomputes_when_an_exception_gains_an_atom(corpus_of):
    c = corpus_of(("TT-001", ("forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x) "
                   "unless EmergencyVehicle(x) & EmergencyMode(x)")),
                  ("TT-002", "forall x. Stopped(x) -> may Proceed(x)"))
    engine = compile_program(c)
    ents = {"e1": "emergency_vehicle", "p1": "pedestrian"}
    before = engine.closure(scene(c, ents, ["PathsCross(e1, p1)", "~CanSee(e1, p1)"]))
    assert [str(a) for a in before.atoms()] == ["MustStop(e1)"]
    monotone = engine.extend(before, [GroundLiteral(F.Atom("Stopped", ("e1",)))])
    assert not monotone.recomputed
    assert [str(a) for a in monotone.atoms()] == ["MayProceed(e1)", "MustStop(e1)"]
    blocked = engine.extend(monotone, [GroundLiteral(F.Atom("EmergencyMode", ("e1",)))])
    assert blocked.recomputed
    assert [str(a) for a in blocked.atoms()] == ["MayProceed(e1)"]


def test_extend_agrees_with_the_full_closure_on_random_corpus_scenes():
    corpus, _ = load_corpus()
    engine = compile_program(corpus)
    rng = random.Random(7)
    for _ in range(60):
        s = random_scene(corpus.vocabulary, engine.program, rng, rng.randint(2, 8))
        sorts = [f for f in s.facts if corpus.vocabulary.predicates[f.atom.pred].sort_of]
        rest = [f for f in s.facts if f not in sorts]
        cut = rng.randint(0, len(rest))
        part = engine.extend(engine.closure(sorts + rest[:cut]), rest[cut:])
        assert part.atoms(hidden=True) == engine.closure(s).atoms(hidden=True)


# ---- what the speed work must keep ------------------------------------------------------------
def test_derivation_of_a_clause_whose_head_holds_every_variable(corpus_of):
    # such atoms keep only their clause index; the premises come back from the head's values
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) & PathsCross(x, y) -> must Yield(x, y)"),
                  ("TT-002", "forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x)"))
    cl = compile_program(c).closure(scene(c, V1P1, ["InPathOf(p1, v1)", "PathsCross(v1, p1)",
                                                   "~CanSee(v1, p1)"]))
    d = cl.derivation("MustYield(v1, p1)")
    assert d is not None and d.rule_id == "TT-001"
    assert [str(p) for p in d.premises] == ["InPathOf(p1, v1)", "PathsCross(v1, p1)"]
    stop = cl.derivation("MustStop(v1)")  # y is not in the head: its value is kept
    assert stop is not None and [str(p) for p in stop.premises] == [
        "PathsCross(v1, p1)", "~CanSee(v1, p1)"]
    assert cl.derivation("MustYield(p1, v1)") is None


def test_atoms_sorted_across_predicates_and_arities_and_read_once(corpus_of):
    c = corpus_of(("TT-001", "forall x, y. InPathOf(y, x) -> must Yield(x, y)"),
                  ("TT-002", "forall x, y. InPathOf(y, x) -> must Stop(x)"))
    ents = {"v2": "vehicle", "v1": "vehicle", "p1": "pedestrian", "p0": "pedestrian"}
    cl = compile_program(c).closure(scene(c, ents, [
        "InPathOf(p1, v2)", "InPathOf(p0, v2)", "InPathOf(p1, v1)"]))
    assert [str(a) for a in cl.atoms()] == [
        "MustStop(v1)", "MustStop(v2)", "MustYield(v1, p1)", "MustYield(v2, p0)",
        "MustYield(v2, p1)"]
    assert all(a.kind is Kind.DERIVED and not a.naf for a in cl.atoms())
    assert cl.atoms() is cl.atoms() and len(cl) == 5


def test_literal_facts_give_the_same_closure_as_ground_literals():
    engine = compile_program(_transitive())
    pairs = [(0, 1), (1, 2), (2, 0), (3, 3)]
    as_lits = [Lit("Edge", (f"n{a}", f"n{b}")) for a, b in pairs]
    assert engine.closure(as_lits).derivations() == engine.closure(edges(pairs)).derivations()


def _interpreted_only(engine):  # type: ignore[no-untyped-def]
    """The engine with every plan interpreted, never compiled."""
    from golsc_rules.closure.plan import interpret_plan

    engine.plan = lambda ci, d: interpret_plan(engine.program.clauses[ci], ci, d, engine._big)
    return engine


def test_interpreted_plans_keep_the_derivations_of_compiled_ones(monkeypatch):
    from golsc_rules.closure import engine as engine_module

    monkeypatch.setattr(engine_module, "INTERPRET", -1)  # the default engine compiles at once
    corpus, _ = load_corpus()
    compiled, interpreted = compile_program(corpus), _interpreted_only(compile_program(corpus))
    rng = random.Random(12)
    for _ in range(40):
        s = random_scene(corpus.vocabulary, compiled.program, rng, rng.randint(2, 30), 3.0)
        assert compiled.closure(s).derivations(hidden=True) == \
            interpreted.closure(s).derivations(hidden=True)
    assert compiled._fns and not compiled._once
    pairs = [(i, (i * 7 + 3) % 11) for i in range(11)] + [(4, 4), (2, 9)]
    slow = _interpreted_only(compile_program(_transitive()))
    fast = compile_program(_transitive())
    for _ in range(2):
        assert slow.closure(edges(pairs)).derivations() == fast.closure(edges(pairs)).derivations()
    assert compile_program(_transitive()).plan(0, 0).source.startswith("def plan(")


def test_exceptions_on_demand_keep_the_eager_closure_and_derivations():
    # auxiliaries are only tested with `not`: a closure computes them for the keys tested,
    # and all of them (with the derivations they would have had) when hidden atoms are read
    corpus, _ = load_corpus()
    lazy, eager = compile_program(corpus), compile_program(corpus)
    eager._lazy = frozenset()
    assert lazy._lazy and all(p.startswith("_unless_") for p in lazy._lazy)
    rng = random.Random(21)
    for _ in range(40):
        s = random_scene(corpus.vocabulary, lazy.program, rng, rng.randint(2, 30), 3.0)
        mine, full = lazy.closure(s), eager.closure(s)
        assert mine.atoms() == full.atoms() and mine._pending and not full._pending
        hidden = [a for a in full.atoms(hidden=True) if a.hidden]
        assert all(a in mine for a in hidden[:20]) and mine._pending  # answered on demand
        absent = {Lit(a.pred, ("nobody",) * len(a.args), Kind.DERIVED) for a in hidden}
        assert not any(a in mine for a in absent)
        assert mine.derivations(hidden=True) == full.derivations(hidden=True)
        assert not mine._pending


def _shapes() -> list[Rule]:
    """Recursion, an exception with a local variable, repeated variables, a 0-ary premise."""
    must, cite = F.Modality.MUST, Citation("t")

    def rule(rid: str, vs: tuple[str, ...], body: F.Formula, head: F.Atom,
             unless: F.Formula | None = None) -> Rule:
        return Rule(rid, rid, cite, RuleLogic(vs, body, (F.Modal(must, head),), unless), ())

    reach = F.Modal(must, F.Atom("Reach", ("x", "y")))
    return [
        rule("SH-001", ("x", "y"), F.Atom("Edge", ("x", "y")), F.Atom("Reach", ("x", "y"))),
        rule("SH-002", ("x", "y"), F.Exists("z", F.And((F.Modal(must, F.Atom(
            "Reach", ("x", "z"))), F.Atom("Edge", ("z", "y"))))), F.Atom("Reach", ("x", "y")),
            F.Atom("Blocked", ("y",))),
        rule("SH-003", ("x",), F.Modal(must, F.Atom("Reach", ("x", "x"))), F.Atom("Loop", ("x",))),
        rule("SH-004", ("x",), F.And((F.Atom("Edge", ("x", "x")), F.Atom("Night", ()))),
             F.Atom("Stop", ("x",))),
        rule("SH-005", ("x", "y"), F.And((reach, F.Atom("Edge", ("y", "x")),
                                          F.Atom("Tag", ("y", "y", "x")))),
             F.Atom("Mark", ("x", "y")),
             F.Exists("z", F.And((F.Atom("Edge", ("x", "z")), F.Atom("Blocked", ("z",)))))),
    ]


def test_interpreted_and_compiled_plans_agree_on_every_plan_shape(monkeypatch):
    from golsc_rules.closure import engine as engine_module

    rng = random.Random(5)
    seen: set[str] = set()
    for _ in range(40):
        n = rng.randint(2, 7)
        lits = [GroundLiteral(F.Atom("Edge", (f"n{rng.randrange(n)}", f"n{rng.randrange(n)}")))
                for _ in range(rng.randint(1, 3 * n))]
        lits += [GroundLiteral(F.Atom("Blocked", (f"n{rng.randrange(n)}",)))]
        lits += [GroundLiteral(F.Atom("Tag", (f"n{a}", f"n{a}", f"n{rng.randrange(n)}")))
                 for a in range(n)]
        lits += [GroundLiteral(F.Atom("Night", ()))] if rng.random() < 0.7 else []
        out = []
        for limit in (10**9, -1):  # everything interpreted; everything compiled
            monkeypatch.setattr(engine_module, "INTERPRET", limit)
            engine = compile_program(_shapes())
            out.append(engine.closure(lits).derivations(hidden=True))
            assert bool(engine._once) == (limit > 0) and bool(engine._fns) == (limit < 0)
        assert out[0] == out[1]
        seen.update(d.rule_id + ("/exception" if d.atom.hidden else "") for d in out[0])
    assert seen >= {"SH-001", "SH-002", "SH-003", "SH-004", "SH-005", "SH-005/exception"}


def test_a_closure_is_freed_without_the_cycle_collector():
    import gc
    import weakref

    corpus, _ = load_corpus()
    engine = compile_program(corpus)
    s = random_scene(corpus.vocabulary, engine.program, random.Random(2), 20)
    gc.disable()
    try:
        cl = engine.closure(s)
        assert cl.atoms() and cl._pending
        state = weakref.ref(cl._state)
        del cl
        assert state() is None
    finally:
        gc.enable()


def test_the_garbage_collector_is_left_as_it_was():
    import gc

    engine = compile_program(_transitive())
    assert gc.isenabled()
    engine.closure(edges([(0, 1), (1, 2)])).atoms()
    assert gc.isenabled()
    gc.disable()
    try:
        assert len(engine.closure(edges([(0, 1), (1, 2)]))) == 3
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_extend_keeps_the_facts_it_was_computed_from():
    engine = compile_program(_transitive())
    before = engine.closure(edges([(0, 1)]))
    after = engine.extend(before, edges([(1, 2)]))
    assert after.facts == tuple(edges([(0, 1), (1, 2)]))
    assert after.atoms() == engine.closure(after.facts).atoms()


def test_scene_generator_is_unchanged_and_fast_for_thousands_of_entities():
    vocab = workload_vocabulary()
    program = compile_program(workload_rules(vocab, seed=0), vocab).program
    a = random_scene(vocab, program, random.Random(3), 40)
    text = "\n".join(map(str, a.facts))  # the scene the generator made before its caches
    assert len(a.facts) == 307 and hashlib.sha256(text.encode()).hexdigest()[:16] == \
        "0a45ef1b184f0e48"
    corpus, _ = load_corpus()
    engine = compile_program(corpus)
    big = random_scene(corpus.vocabulary, engine.program, random.Random(3), 2000)
    assert len(big.entities) == 2000 and len(big.facts) > 8000  # took 10 s before the caches


# ---- the commands ------------------------------------------------------------------------------
@pytest.fixture
def planted(tmp_path: Path) -> tuple[Path, Path]:
    rules = block("TT-001", "forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x) "
                  "unless EmergencyVehicle(x) & EmergencyMode(x)") + \
        block("TT-002", "forall x, y. must Stop(x) & InPathOf(y, x) -> must Yield(x, y)")
    root = write_corpus(tmp_path / "corpus", {"t.rules": rules}, VOCAB_TEXT)
    facts = tmp_path / "scene.json"
    facts.write_text(json.dumps({"entities": V1P1, "facts": [
        "PathsCross(v1, p1)", "~CanSee(v1, p1)", "InPathOf(p1, v1)"]}), encoding="utf-8")
    return root, facts


def test_closure_command_text_and_json(planted):
    root, facts = planted
    text = run_cli("closure", "--facts", facts, "--rules", root)
    assert text.code == 0, text.output
    assert text.stdout.splitlines() == [
        "MustStop(v1)",
        "  by TT-001: PathsCross(v1, p1), ~CanSee(v1, p1)",
        "  unless (none known): EmergencyVehicle(v1) & EmergencyMode(v1)",
        "MustYield(v1, p1)",
        "  by TT-002: MustStop(v1), InPathOf(p1, v1)",
        "2 derived atoms"]
    out = run_cli("closure", "--facts", facts, "--rules", root, "--format", "json")
    assert out.code == 0
    data = json.loads(out.stdout)
    assert [(d["atom"], d["rule"], d["premises"]) for d in data] == [
        ("MustStop(v1)", "TT-001", ["PathsCross(v1, p1)", "~CanSee(v1, p1)"]),
        ("MustYield(v1, p1)", "TT-002", ["MustStop(v1)", "InPathOf(p1, v1)"])]


@pytest.mark.parametrize("content, code, where", [
    ('{"entities": {"v1": "vehicle"}, "facts": ["Stopped(p9)"]}', "E136", ":1:"),
    ('{"entities": {"v1": "vehicle",\n "p1": "pedestrian"', "E130", ":2:"),
    ('{"entities": {"v1": "vehicle"},\n "facts": ["Stopped(v1)", "~Stopped(v1)"]}', "E137", ":2:"),
    ('{"entities": {"v1": "vehicle"}, "facts": ["Stoped(v1)"]}', "V201", ":1:"),
    ('{"entities": {"p1": "pedestrian"}, "facts": ["EmergencyMode(p1)"]}', "V203", ":1:"),
])
def test_closure_command_reports_bad_scenes(planted, tmp_path, content, code, where):
    root, _ = planted
    bad = tmp_path / "bad.json"
    bad.write_text(content, encoding="utf-8")
    out = run_cli("closure", "--facts", bad, "--rules", root)
    assert out.code == 2
    assert f"bad.json{where}" in out.stderr and code in out.stderr and "help:" in out.stderr
    assert "Traceback" not in out.output


def test_export_command_asp_and_unknown_format(planted):
    root, facts = planted
    out = run_cli("export", "--to", "asp", "--rules", root, "--facts", facts)
    assert out.code == 0, out.output
    assert "must_stop(X) :- paths_cross(X,Y), -can_see(X,Y), not _unless_tt_001_1(X)." \
        in out.stdout
    assert "-can_see(v1,p1)." in out.stdout and "#show must_yield/2." in out.stdout
    bad = run_cli("export", "--to", "nope", "--rules", root)
    assert bad.code == 2 and "asp" in bad.stderr


def test_interpreted_plans_have_the_steps_of_the_generated_source():
    """`plan._steps` (what the first closure interprets) must be the steps `_generate` writes
    the compiled source from, for every driver of every clause and existence plan."""
    from golsc_rules.closure.engine import _existence
    from golsc_rules.closure.plan import _generate, _steps

    corpus, _ = load_corpus()
    vocab = workload_vocabulary()
    for rules, v in ((corpus.rules, corpus.vocabulary), (workload_rules(vocab, depth=3), vocab)):
        engine = compile_program(rules, v)
        for clause in engine.program.clauses:
            drivers = [i for i, b in enumerate(clause.body) if not b.naf]
            for c, ds in ((clause, drivers), (_existence(clause), [0])):
                for d in ds:
                    g = _generate(c, d, engine._big)
                    assert _steps(c, d, engine._big) == (g.ops, g.slots, len(g.variables))


def test_a_fresh_engine_gives_the_closure_of_a_warm_one():
    corpus, _ = load_corpus()
    warm = compile_program(corpus)
    for n in (5, 60):
        scene = random_scene(corpus.vocabulary, warm.program, random.Random(n), n)
        warm.closure(scene)
        expected = warm.closure(scene)  # compiled plans
        cold = compile_program(corpus).closure(scene)  # interpreted plans, a new lowering
        assert cold.atoms(hidden=True) == expected.atoms(hidden=True)
        assert cold.derivations(hidden=True) == expected.derivations(hidden=True)


def test_membership_checks_of_exceptions_answer_as_their_existence_plans():
    """An exception clause whose head binds every variable is checked by membership tests
    (`engine._membership`); on the corpus they must agree with the existence plan."""
    from golsc_rules.closure.engine import _existence, _membership, to_key
    from golsc_rules.closure.plan import compile_plan

    corpus, _ = load_corpus()
    engine = compile_program(corpus)
    scene = random_scene(corpus.vocabulary, engine.program, random.Random(7), 40)
    closure = engine.closure(scene)
    state = closure._complete()
    entities = sorted({a for f in scene.facts for a in f.atom.args})
    rng = random.Random(1)
    checked = held = 0
    for ci, clause in enumerate(engine.program.clauses):
        test = _membership(clause, engine._names[ci])
        if test is None or not clause.head.pred.startswith("_unless_"):
            continue
        arity = len(clause.head.args)
        keys = [to_key(tuple(rng.choice(entities) for _ in range(arity))) for _ in range(20)]
        keys += list(state.R[clause.head.pred])[:20]
        plan = compile_plan(_existence(clause), ci, 0, engine._big).fn
        for key in keys:
            state.R["\x00found"] = {}
            expected = bool(plan(state.R, state.index, (key,), ci))
            assert test(state.R, key) is expected, (clause, key)
            checked += 1
            held += expected
    assert checked > 1000 and held > 0


def test_an_engine_for_rules_compiled_before_gives_the_first_engines_closure():
    """A new engine for the same rule objects reuses the cached lowering, tables and plans
    (`ir.program`, `closure.plan`): it must give the closure and derivations of an engine made
    from a first lowering."""
    from golsc_rules.ir.program import clear_cache

    corpus, _ = load_corpus()
    clear_cache()
    first = compile_program(corpus)
    scene = random_scene(corpus.vocabulary, first.program, random.Random(11), 80)
    expected = first.closure(scene)
    again = compile_program(corpus)
    assert again.program is first.program
    got = again.closure(scene)
    assert got.atoms() == expected.atoms()
    assert got.derivations(hidden=True) == expected.derivations(hidden=True)
