"""Sort inference over `|`: a branch that does not mention a variable does not narrow it.

Regression: FD-002 (`... & (Tailgated(x) | ... | LargeVehicle(y) | ...)`) gave y the sort
large_vehicle in every branch, so the closure fired the rule only behind a large vehicle.
"""

from __future__ import annotations

from conftest import fol_logic
from golsc_rules.closure import compile_program
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.formula import Atom
from golsc_rules.ir.program import lower


def test_a_sort_in_one_branch_does_not_narrow_the_other_branches(vocab):
    _, sorts, diags = fol_logic("forall x, y. InPathOf(y, x) & (Stopped(x) | EmergencyVehicle(y))"
                                " -> must Yield(x, y)", vocab)
    assert diags == []
    assert dict(sorts) == {"x": "road_user", "y": "road_user"}


def test_branches_that_all_mention_a_variable_still_widen_to_the_join(vocab):
    _, sorts, diags = fol_logic("forall x, y. InPathOf(y, x) & (Pedestrian(y) | Vehicle(y))"
                                " -> must Yield(x, y)", vocab)
    assert diags == []
    assert dict(sorts) == {"x": "road_user", "y": "road_user"}


def test_the_fd002_rule_fires_when_tailgated_behind_a_car():
    corpus, _ = load_corpus(None, None)
    fd002 = [r for r in corpus.rules if r.id == "FD-002"]
    clauses = lower(fd002, corpus.vocabulary).clauses
    tailgated = [c for c in clauses if any(b.pred == "Tailgated" for b in c.body)]
    assert tailgated and all(b.pred != "LargeVehicle" for b in tailgated[0].body)
    engine = compile_program(fd002, corpus.vocabulary)
    facts = [GroundLiteral(Atom(p, a)) for p, a in [
        ("Vehicle", ("v1",)), ("RoadUser", ("v1",)), ("Vehicle", ("v2",)), ("RoadUser", ("v2",)),
        ("Following", ("v1", "v2")), ("HeadwayBelow4s", ("v1", "v2")), ("Tailgated", ("v1",))]]
    assert "ShouldIncreaseHeadway(v1, v2)" in engine.closure(facts)
