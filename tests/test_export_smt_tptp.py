"""SMT-LIB 2 and TPTP exports: Z3 reads them back and agrees with the closure.

- SMT-LIB with a scene (the ground completion): z3 parses it; its model is unique and is the
  closure; each derived atom is entailed, each other declared atom is not. Also through the
  `z3` binary that ships with z3-solver, on the CLI's output.
- The rules alone (first-order completion), SMT-LIB and TPTP: with a small scene added (closed
  world, distinct entities, quantifiers instantiated over the entities), Z3 gives the closure.
- TPTP: a syntax check with our own tokenizer (every statement `fof(name, role, formula).`,
  balanced, unique names, bound variables), and a translation back to Z3 formulas.
"""

from __future__ import annotations

import itertools
import json
import random
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
import z3
from conftest import run_cli
from graphs import random_graph, reach_rules

from golsc_rules.closure import compile_program
from golsc_rules.closure.generate import random_scene
from golsc_rules.export import smtlib, tptp
from golsc_rules.export.encoding import ground
from golsc_rules.ir import formula as F
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Kind, Program
from golsc_rules.ir.scene import Scene

Atom = tuple[str, tuple[str, ...]]


@pytest.fixture(scope="module")
def bundled():
    corpus, _ = load_corpus()
    return corpus, compile_program(corpus)


def closure_atoms(engine, scene, hidden: bool = False) -> set[str]:  # type: ignore[no-untyped-def]
    return {str(a) for a in engine.closure(scene).atoms(hidden)}


def scenes(bundled, seed: int, count: int, most: int = 8) -> list[Scene]:
    corpus, engine = bundled
    rng = random.Random(seed)
    return [random_scene(corpus.vocabulary, engine.program, rng, rng.randint(2, most))
            for _ in range(count)]


def unique_model(solver: z3.Solver, atoms: list[z3.BoolRef]) -> dict[str, bool]:
    """The atoms' values in the model, after checking no other model flips one of them."""
    assert solver.check() == z3.sat
    model = solver.model()
    values = {str(a): z3.is_true(model.eval(a, model_completion=True)) for a in atoms}
    solver.push()
    solver.add(z3.Or([z3.Not(a) if values[str(a)] else a for a in atoms] or [z3.BoolVal(False)]))
    assert solver.check() == z3.unsat, "the export has more than one model"
    solver.pop()
    return values


# ---- SMT-LIB, ground over a scene ---------------------------------------------------------------
def smt_ground_derived(text: str, scene: Scene) -> tuple[z3.Solver, list[z3.BoolRef]]:
    solver = z3.Solver()
    solver.add(z3.parse_smt2_string(text))
    facts = {str(f) for f in scene.facts}
    names = re.findall(r"^\(declare-const \|([^|]+)\| Bool\)$", text, re.MULTILINE)
    return solver, [z3.Bool(n) for n in names if n not in facts]


def test_smtlib_scene_export_is_the_closure_on_60_random_scenes(bundled):
    _smtlib_scenes_agree(bundled, 60, 125)


@pytest.mark.slow
def test_smtlib_scene_export_is_the_closure_on_400_random_scenes(bundled):
    _smtlib_scenes_agree(bundled, 400, 800)


def _smtlib_scenes_agree(bundled, count: int, least: int) -> None:  # type: ignore[no-untyped-def]
    corpus, engine = bundled
    derived = 0
    for i, scene in enumerate(scenes(bundled, 314, count)):
        text = smtlib.export(engine.program, corpus.vocabulary, scene)
        solver, atoms = smt_ground_derived(text, scene)
        values = unique_model(solver, atoms)
        true = {n for n, v in values.items() if v and "@" not in n}
        assert true == closure_atoms(engine, scene, hidden=True), f"scene {i}"
        derived += len(closure_atoms(engine, scene))
    assert derived > least


def test_smtlib_each_derived_atom_entailed_and_no_other(bundled):
    corpus, engine = bundled
    checked = 0
    for scene in scenes(bundled, 27, 15):
        text = smtlib.export(engine.program, corpus.vocabulary, scene)
        solver, atoms = smt_ground_derived(text, scene)
        expected = closure_atoms(engine, scene, hidden=True)
        for a in atoms:
            solver.push()
            solver.add(z3.Not(a) if str(a) in expected else a)
            assert solver.check() == z3.unsat if str(a) in expected else z3.sat, str(a)
            solver.pop()
            checked += 1
    assert checked > 300


def test_smtlib_export_read_by_the_z3_binary(tmp_path: Path):
    binary = Path(sys.executable).with_name("z3")
    if not binary.is_file():
        pytest.skip("no z3 binary next to the interpreter")
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({
        "entities": {"v1": "vehicle", "v2": "vehicle"},
        "facts": ["AtAllWayStop(v1)", "AtAllWayStop(v2)", "Stopped(v1)", "CrossTraffic(v2, v1)",
                  "ArrivedBefore(v2, v1)", "PathsCross(v1, v2)"]}), encoding="utf-8")
    exported = run_cli("export", "--to", "smtlib", "--facts", scene)
    assert exported.code == 0, exported.output
    queries = "".join(f"(push)(assert (not |{a}|))(check-sat)(pop)"
                      for a in ("MustYield(v1, v2)", "MustStop(v1)", "MayProceed(v1)"))
    path = tmp_path / "scene.smt2"
    path.write_text(exported.stdout + queries, encoding="utf-8")
    out = subprocess.run([str(binary), str(path)], capture_output=True, text=True, timeout=60,
                         check=False)
    # the export's own (check-sat), then: entailed, entailed, not entailed (blocked)
    assert out.stdout.split() == ["sat", "unsat", "unsat", "sat"], out.stdout + out.stderr


# ---- the rules alone (first-order completion), with a small scene added ---------------------
def instantiate(e: z3.ExprRef, consts: list[z3.ExprRef]) -> z3.ExprRef:
    """Replace each quantifier by the conjunction (disjunction) of its instances over consts:
    the domain-closure reading of a scene's entities."""
    if z3.is_quantifier(e):
        parts = [instantiate(z3.substitute_vars(e.body(), *reversed(combo)), consts)
                 for combo in itertools.product(consts, repeat=e.num_vars())]
        return z3.And(parts) if e.is_forall() else z3.Or(parts)
    if z3.is_app(e) and e.num_args() > 0:
        return e.decl()(*[instantiate(c, consts) for c in e.children()])
    return e


def scene_predicates(program: Program, vocab) -> dict[str, int]:  # type: ignore[no-untyped-def]
    out = {lit.name: len(lit.args) for c in program.clauses for lit in c.body
           if lit.kind is not Kind.DERIVED}
    out.update((vocab.sort_predicate(s), 1) for s in vocab.sorts)
    return out


def closed_world(scene: Scene, preds: dict[str, int]) -> set[Atom]:
    reported = {(("~" if f.negated else "") + f.atom.pred, f.atom.args) for f in scene.facts}
    return {a for a in reported if a[0] in preds}


def derived_atoms(program: Program, entities: list[str]) -> list[Atom]:
    arity = {c.head.pred: len(c.head.args) for c in program.clauses}
    return [(p, args) for p in sorted(arity)
            for args in itertools.product(entities, repeat=arity[p])]


def check_first_order(assertions: list[z3.ExprRef], app, program: Program, scene: Scene,
                      engine, preds: dict[str, int]) -> int:  # type: ignore[no-untyped-def]
    """Ground the rules-only export over the scene (closed world) and compare with the
    closure: the model is unique, the true derived atoms are the closure's."""
    ents = [n for n, _ in scene.entities]
    consts = [app.const(e) for e in ents]
    solver = z3.Solver()
    solver.add(*[instantiate(a, consts) for a in assertions])
    if len(consts) > 1:
        solver.add(z3.Distinct(*consts))
    true = closed_world(scene, preds)
    for p, n in preds.items():
        for args in itertools.product(ents, repeat=n):
            atom = app.atom(p, args)
            solver.add(atom if (p, args) in true else z3.Not(atom))
    atoms = derived_atoms(program, ents)
    values = unique_model(solver, [app.atom(p, args) for p, args in atoms])
    got = {f"{p}({', '.join(args)})" for (p, args), v in zip(atoms, values.values()) if v}
    assert got == closure_atoms(engine, scene, hidden=True)
    return len(got)


@dataclass
class SmtNames:
    """z3 terms of the SMT-LIB rules-only export's symbols (same names, same signatures)."""

    entity = z3.DeclareSort("Entity")

    def const(self, name: str) -> z3.ExprRef:
        return z3.Const(name, self.entity)

    def atom(self, pred: str, args: tuple[str, ...]) -> z3.BoolRef:
        if not args:
            return z3.Bool(pred)
        f = z3.Function(pred, *([self.entity] * len(args)), z3.BoolSort())
        return f(*[self.const(a) for a in args])


def test_smtlib_rules_export_with_a_scene_is_the_closure(bundled):
    corpus, engine = bundled
    text = smtlib.export(engine.program, corpus.vocabulary)
    assert "\n(check-sat)" not in text and "(set-logic UF)" in text
    assertions = list(z3.parse_smt2_string(text))
    preds = scene_predicates(engine.program, corpus.vocabulary)
    # one scene of three entities (the grounding of every rule over it is the cost)
    assert sum(check_first_order(assertions, SmtNames(), engine.program, scene, engine, preds)
               for scene in scenes(bundled, 99, 2, most=3)[1:]) > 30


# ---- TPTP: tokenizer, syntax check, translation back to z3 ------------------------------------
_TOKEN = re.compile(r"""\s+|%[^\n]*|(?P<tok>'(?:[^'\\]|\\.)*'|<=>|=>|!=|\$true|\$false
                        |[A-Za-z][A-Za-z0-9_]*|[0-9]+|[()\[\],.:&|~!?=])""", re.VERBOSE)


def tokens(text: str) -> list[str]:
    out, pos = [], 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        assert m is not None, f"bad character at {pos}: {text[pos:pos + 20]!r}"
        if m.group("tok"):
            out.append(m.group("tok"))
        pos = m.end()
    return out


class TptpReader:
    """A recursive-descent reader of the FOF we write, building z3 formulas; it also checks
    the shape: `fof(name, role, formula).`, unique names, every variable bound."""

    def __init__(self, text: str) -> None:
        self.toks = tokens(text)
        self.i = 0
        self.entity = z3.DeclareSort("TptpEntity")
        self.bound: list[dict[str, z3.ExprRef]] = []

    def peek(self) -> str | None:
        return self.toks[self.i] if self.i < len(self.toks) else None

    def take(self, expected: str | None = None) -> str:
        tok = self.peek()
        assert tok is not None, "unexpected end of input"
        assert expected is None or tok == expected, f"expected {expected!r}, got {tok!r}"
        self.i += 1
        return tok

    def statements(self) -> list[tuple[str, str, z3.BoolRef]]:
        out = []
        while self.peek() is not None:
            self.take("fof")
            self.take("(")
            name = self.take()
            assert re.fullmatch(r"[a-z][A-Za-z0-9_]*|[0-9]+", name), name
            self.take(",")
            role = self.take()
            assert role in ("axiom", "hypothesis", "conjecture"), role
            self.take(",")
            formula = self.formula()
            self.take(")")
            self.take(".")
            out.append((name, role, formula))
        names = [n for n, _, _ in out]
        assert len(names) == len(set(names)), "formula names must be unique"
        return out

    def formula(self) -> z3.BoolRef:
        left = self.unit()
        op = self.peek()
        if op in ("<=>", "=>"):
            self.take()
            right = self.unit()
            return left == right if op == "<=>" else z3.Implies(left, right)
        if op in ("&", "|"):
            parts = [left]
            while self.peek() == op:
                self.take()
                parts.append(self.unit())
            return z3.And(parts) if op == "&" else z3.Or(parts)
        return left

    def unit(self) -> z3.BoolRef:
        tok = self.peek()
        if tok == "~":
            self.take()
            return z3.Not(self.unit())
        if tok in ("!", "?"):
            return self.quantified()
        if tok == "(":
            self.take()
            inner = self.formula()
            self.take(")")
            return inner
        if tok in ("$true", "$false"):
            self.take()
            return z3.BoolVal(tok == "$true")
        return self.atomic()

    def quantified(self) -> z3.BoolRef:
        kind = self.take()
        self.take("[")
        names = [self.take()]
        while self.peek() == ",":
            self.take()
            names.append(self.take())
        self.take("]")
        self.take(":")
        assert all(re.fullmatch(r"[A-Z][A-Za-z0-9_]*", n) for n in names), names
        variables = {n: z3.Const(f"var!{n}", self.entity) for n in names}
        self.bound.append(variables)
        body = self.unit()
        self.bound.pop()
        vs = list(variables.values())
        return z3.ForAll(vs, body) if kind == "!" else z3.Exists(vs, body)

    def atomic(self) -> z3.BoolRef:
        name = self.take()
        if self.peek() in ("=", "!="):
            op = self.take()
            left, right = self.term(name), self.term(self.take())
            return left == right if op == "=" else left != right
        args = []
        if self.peek() == "(":
            self.take()
            args.append(self.term(self.take()))
            while self.peek() == ",":
                self.take()
                args.append(self.term(self.take()))
            self.take(")")
        assert name[0].islower() or name[0] == "'", f"bad predicate {name}"
        return self.atom(name, args)

    def term(self, tok: str) -> z3.ExprRef:
        if tok[0].isupper():
            scope = next((s for s in reversed(self.bound) if tok in s), None)
            assert scope is not None, f"unbound variable {tok}"
            return scope[tok]
        assert tok[0].islower() or tok[0] == "'", f"bad term {tok}"
        return z3.Const(tok, self.entity)

    def atom(self, name: str, args: list[z3.ExprRef]) -> z3.BoolRef:
        if not args:
            return z3.Bool(f"p!{name}")
        f = z3.Function(f"p!{name}", *([self.entity] * len(args)), z3.BoolSort())
        return f(*args)


@dataclass
class TptpNames:
    """z3 terms of the TPTP export's symbols, as the reader builds them."""

    reader: TptpReader

    def const(self, name: str) -> z3.ExprRef:
        return z3.Const(tptp.constant(name), self.reader.entity)

    def atom(self, pred: str, args: tuple[str, ...]) -> z3.BoolRef:
        return self.reader.atom(tptp.predicate(pred), [self.const(a) for a in args])


def test_tptp_rules_export_is_well_formed(bundled):
    corpus, engine = bundled
    text = tptp.export(engine.program, corpus.vocabulary)
    assert text.count("(") == text.count(")") and text.count("[") == text.count("]")
    statements = TptpReader(text).statements()
    defs = [n for n, _, _ in statements if n.startswith("def_")]
    assert len(defs) == len({c.head.pred for c in engine.program.clauses})
    assert all(role == "axiom" for _, role, _ in statements)
    assert any(n.startswith("sort_") for n, _, _ in statements)


def test_tptp_rules_export_with_a_scene_is_the_closure(bundled):
    corpus, engine = bundled
    reader = TptpReader(tptp.export(engine.program, corpus.vocabulary))
    assertions = [f for _, _, f in reader.statements()]
    preds = scene_predicates(engine.program, corpus.vocabulary)
    assert sum(check_first_order(assertions, TptpNames(reader), engine.program, scene, engine,
                                 preds) for scene in scenes(bundled, 99, 2, most=3)[1:]) > 30


def mentioned(program: Program, scene: Scene) -> list[Atom]:
    """The derived atoms a ground export defines; the others appear nowhere, so no prover
    derives them (nor their negation)."""
    return [(s.name, s.args) for s in ground(program, scene).derived]


def test_tptp_scene_export_read_back_is_the_closure(bundled):
    corpus, engine = bundled
    for i, scene in enumerate(scenes(bundled, 2718, 20)):
        reader = TptpReader(tptp.export(engine.program, corpus.vocabulary, scene))
        statements = reader.statements()
        assert statements[0][0] == "distinct_entities"
        solver = z3.Solver()
        solver.add(*[f for _, _, f in statements])
        names = TptpNames(reader)
        expected = closure_atoms(engine, scene, hidden=True)
        atoms = mentioned(engine.program, scene)
        values = unique_model(solver, [names.atom(p, a) for p, a in atoms])
        got = {f"{p}({', '.join(a)})" for (p, a), v in zip(atoms, values.values()) if v}
        assert got == expected, f"scene {i}"


def test_tptp_tokenizer_rejects_what_is_not_tptp():
    with pytest.raises(AssertionError):
        TptpReader("fof(a, axiom, p(X)).").statements()  # unbound variable
    with pytest.raises(AssertionError):
        TptpReader("fof(a, axiom, p(a)). fof(a, axiom, q(a)).").statements()  # same name
    with pytest.raises(AssertionError):
        TptpReader("fof(a, axiom, (p(a) & q(a)).").statements()  # unbalanced
    with pytest.raises(AssertionError):
        tokens("fof(a, axiom, p(a) # q).")


# ---- recursion: the unrolled ground completion ------------------------------------------------
def reach_program() -> Program:
    return compile_program(reach_rules()).program


def test_recursive_rules_exported_unrolled_agree_with_the_closure():
    program = reach_program()
    engine = compile_program(program)
    rng = random.Random(4)
    total = 0
    for _ in range(25):
        scene = random_graph(rng, 6)
        expected = closure_atoms(engine, scene, hidden=True)
        solver, atoms = smt_ground_derived(smtlib.export(program, None, scene), scene)
        values = unique_model(solver, atoms)
        assert {a for a, v in values.items() if v and "@" not in a} == expected
        reader = TptpReader(tptp.export(program, None, scene))
        solver = z3.Solver()
        solver.add(*[f for _, _, f in reader.statements()])
        atoms2 = mentioned(program, scene)
        names = TptpNames(reader)
        values2 = unique_model(solver, [names.atom(p, a) for p, a in atoms2])
        got = {f"{p}({', '.join(a)})" for (p, a), v in zip(atoms2, values2.values()) if v}
        assert got == expected
        total += len(expected)
    assert total > 40


# ---- the CLI -------------------------------------------------------------------------------
@pytest.mark.parametrize("to", ["smtlib", "tptp"])
def test_export_command_is_deterministic(to, tmp_path: Path):
    scene = tmp_path / "scene.json"
    scene.write_text(json.dumps({"entities": {"v1": "vehicle", "p1": "pedestrian"},
                                 "facts": ["InPathOf(p1, v1)", "~CanSee(v1, p1)"]}),
                     encoding="utf-8")
    first = run_cli("export", "--to", to, "--facts", scene)
    second = run_cli("export", "--to", to, "--facts", scene)
    rules = run_cli("export", "--to", to)
    assert first.code == second.code == rules.code == 0, first.output + rules.output
    assert first.stdout == second.stdout
    assert ("|MustSlow(v1)|" if to == "smtlib" else "mustSlow(v1) <=>") in first.stdout
    assert len(rules.stdout) > 10_000


def test_export_help_lists_the_formats():
    out = run_cli("export", "--help")
    assert out.code == 0 and all(f in out.stdout for f in ("asp", "smtlib", "tptp"))


def test_entity_names_that_are_not_tptp_lower_words_are_quoted(bundled):
    corpus, engine = bundled
    lits = [GroundLiteral(F.Atom(p, ("_car",))) for p in ("Vehicle", "RoadUser", "AtAllWayStop")]
    scene = Scene((("_car", "vehicle"),), tuple(lits))
    text = tptp.export(engine.program, corpus.vocabulary, scene)
    assert "fof(fact_1, axiom, vehicle('_car'))." in text
    reader = TptpReader(text)
    solver = z3.Solver()
    solver.add(*[f for _, _, f in reader.statements()])
    names = TptpNames(reader)
    atoms = mentioned(engine.program, scene)
    values = unique_model(solver, [names.atom(p, a) for p, a in atoms])
    got = {f"{p}({', '.join(a)})" for (p, a), v in zip(atoms, values.values()) if v}
    assert "MustStop(_car)" in got and got == closure_atoms(engine, scene, hidden=True)
    smt = smtlib.export(engine.program, corpus.vocabulary, scene)
    solver, smt_atoms = smt_ground_derived(smt, scene)
    assert {a for a, v in unique_model(solver, smt_atoms).items() if v} == got
