"""No scene of the regression suite tells a road user to yield to someone who owes it the yield.

The roadside unit sends what the closure derives to vehicles, so "x must (or should) yield to y"
together with "y must yield to x" is a wrong instruction to one of them, whichever rules derive
it. The one exception is a rule that states that case: RW-003 (and the handbook's RW-002), give
up the right-of-way to a road user that fails to yield; it may tell x to yield to a y that owes x
the yield, but only on the observed evidence that y is failing to (`NotSlowingFor(y, x)`), never
because y is merely close.

The check runs the real closure of the bundled corpus over every case of the bundled suite; a
yield counts as "because of the stated case" only when the closure of the corpus without those
rules no longer derives it."""

from __future__ import annotations

import shutil

import pytest

from golsc_rules.closure import compile_program
from golsc_rules.closure.engine import Engine
from golsc_rules.ir.cases import Case, load_cases
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.resources import corpus_dir

# The rules that state the case, with the observable that is their evidence: the yield of x to y
# is allowed when the scene reports EVIDENCE(y, x).
STATED_CASE = {"RW-003": "NotSlowingFor"}
YIELDS = ("MustYield", "ShouldYield")


_LOADED: dict[int, tuple[Corpus, list[Case]]] = {}


def _suite(corpus: Corpus) -> list[Case]:
    """The suite's cases, loaded once per corpus object (the bundled one is shared)."""
    found = _LOADED.get(id(corpus))
    if found is not None and found[0] is corpus:
        return found[1]
    cases, diags = load_cases(sorted((corpus_dir() / "tests").glob("*.tests")), corpus.vocabulary,
                              corpus.english, {r.id for r in corpus.rules})
    assert not diags, [str(d) for d in diags]
    _LOADED[id(corpus)] = (corpus, cases)
    return cases


def _reported(case: Case, pred: str, args: tuple[str, ...]) -> bool:
    return any(f.atom.pred == pred and tuple(f.atom.args) == args and not f.negated
               for f in case.scene.facts)


def wrong_yields(corpus: Corpus, cases: list[Case]) -> list[str]:
    """Each derived "x yields to y" (must or should) where y must yield to x, and neither the
    stated case nor its evidence explains it: '<case>: <atom> by <rule> while MustYield(y, x)'."""
    full: Engine = compile_program(corpus)
    without = compile_program([r for r in corpus.rules if r.id not in STATED_CASE],
                              corpus.vocabulary)
    found = []
    for case in cases:
        closure = full.closure(case.scene)
        atoms = {(a.pred, a.args) for a in closure.atoms()}
        reduced = None
        for pred, (x, y) in sorted(a for a in atoms if a[0] in YIELDS):
            if ("MustYield", (y, x)) not in atoms:
                continue
            reduced = reduced if reduced is not None else {
                (a.pred, a.args) for a in without.closure(case.scene).atoms()}
            d = closure.derivation(f"{pred}({x}, {y})")
            rule = d.rule_id if d is not None else "?"
            explained = ((pred, (x, y)) not in reduced and rule in STATED_CASE
                         and _reported(case, STATED_CASE[rule], (y, x)))
            if not explained:
                found.append(f"{case.id}: {pred}({x}, {y}) by {rule} while MustYield({y}, {x})")
    return found


@pytest.fixture(scope="module")
def bundled() -> Corpus:
    corpus, diags = load_corpus()
    assert not [d for d in diags if d.severity.name == "ERROR"]
    return corpus


def test_no_scene_of_the_suite_tells_a_road_user_to_yield_to_one_that_owes_it_the_yield(bundled):
    assert wrong_yields(bundled, _suite(bundled)) == []


def test_the_stated_case_is_exercised_and_needs_its_evidence(bundled):
    """RW-003 does tell a road user to yield to one that owes it the yield in the suite (so the
    allowance is not dead), and each time the scene reports that the other is not slowing."""
    full = compile_program(bundled)
    seen = []
    for case in _suite(bundled):
        closure = full.closure(case.scene)
        for d in closure.derivations():
            if d.rule_id in STATED_CASE:
                x, y = d.atom.args
                seen.append(case.id)
                assert _reported(case, STATED_CASE[d.rule_id], (y, x)), case.id
    assert "RW-003-pos" in seen


def test_the_check_catches_the_old_reading_of_rw003(bundled, tmp_path):
    """Planted: RW-003 as it was (closeness, `Hazard`, read as failing to yield). The check finds
    the pedestrian in a crosswalk told to yield to the car that owes it the yield."""
    rules = tmp_path / "rules"
    shutil.copytree(corpus_dir() / "rules", rules)
    path = rules / "10-right-of-way.rules"
    text = path.read_text()
    new = ("  fol forall x, y. must Yield(y, x) & NotSlowingFor(y, x) -> should Yield(x, y)\n"
           "  english \"If y must yield to x and y is not slowing for x, then x should yield to y.\"")
    old = ("  fol forall x, y. must Yield(y, x) & Hazard(y, x) -> should Yield(x, y)\n"
           "  english \"If y must yield to x and y is a hazard to x, then x should yield to y.\"")
    assert new in text
    path.write_text(text.replace(new, old))
    planted, diags = load_corpus([rules], [corpus_dir() / "vocab"])
    assert not [d for d in diags if d.severity.name == "ERROR"], [str(d) for d in diags]
    found = wrong_yields(planted, _suite(planted))
    assert any(f.startswith("RW-003-neg-crosswalk-pedestrian: ShouldYield(p1, v1) by RW-003")
               for f in found), found


def test_the_check_catches_a_planted_wrong_duty(bundled, tmp_path):
    """Planted: SH-005 as it was (any oncoming large vehicle, even one that owes the turner the
    yield). The check finds the left turner already inside the intersection told to yield."""
    rules = tmp_path / "rules"
    shutil.copytree(corpus_dir() / "rules", rules)
    path = rules / "21-sharing-the-road.rules"
    text = path.read_text()
    start = text.index("rule SH-005 ")
    end = text.index("# ==== Buses, streetcars", start)
    path.write_text(text[:start] + '''rule SH-005 "Do not turn left in front of an oncoming large vehicle"
  handbook "Sharing the road > Misjudged truck speed"
  fol forall x, y. Vehicle(x) & TurningLeft(x) & LargeVehicle(y) & Oncoming(y, x)
        -> should Yield(x, y)

''' + text[end:])
    planted, diags = load_corpus([rules], [corpus_dir() / "vocab"])
    assert not [d for d in diags if d.severity.name == "ERROR"], [str(d) for d in diags]
    found = wrong_yields(planted, _suite(planted))
    assert any(f.startswith("SH-005-neg-exception-owes-yield: ShouldYield(v1, t1) by SH-005")
               for f in found), found

