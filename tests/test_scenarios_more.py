"""The replay scenarios beyond the first five: an unprotected left turn with four vehicles, a
three-way tie at an all-way stop, two minor-road-to-major-road T junctions (issue 8)."""

from __future__ import annotations

import dataclasses

import pytest

from golsc_rules.sim.replay import Observation, replay
from golsc_rules.sim.scenarios import SCENARIOS
from golsc_rules.sim.world import Layout, Scenario, build_network

NEW = ("unprotected_left", "all_way_deadlock", "junction_a", "junction_b")
# [s] a round in which the victim cannot see the hazard, another vehicle can, and sharing gives
# the victim a duty towards it (checked with `full` while building the scenarios)
HIDDEN_AT = {"unprotected_left": 4.0, "all_way_deadlock": 3.0, "junction_a": 2.5,
             "junction_b": 5.5}
WITNESS = {"unprotected_left": "v4", "all_way_deadlock": "v3", "junction_a": "v3",
           "junction_b": "v3"}
# how the witness states the victim's approach (world.Layout.control, in the corpus's words)
CONTROL = {"unprotected_left": ("AtUncontrolledIntersection(v1)",),
           "all_way_deadlock": ("AtAllWayStop(v1)", "FacesStopSign(v1)"),
           "junction_a": ("AtUncontrolledIntersection(v1)", "OnTerminatingRoad(v1)"),
           "junction_b": ("FacesYieldSign(v1)",)}


def _last_round(scenario: Scenario, at: float) -> Observation:
    """The observation of the round at `at` [s] of a replay without communication."""
    cut = dataclasses.replace(scenario, duration=at + 0.5)
    _, kept = replay(cut, "none", 25, 0, keep_rounds=True)
    assert kept[-1].time == pytest.approx(at)
    return kept[-1]


def test_all_runs_the_nine_scenarios_built_so_far() -> None:
    assert set(NEW) <= set(SCENARIOS) and len(SCENARIOS) == 9
    for name in NEW:
        scenario = SCENARIOS[name]
        assert scenario.name == name and scenario.rules and scenario.hazard
        controlled = [a for a in scenario.actors if a.controlled]
        assert len(controlled) == (4 if name == "unprotected_left" else 3)
        assert scenario.victim in {a.name for a in controlled}


# the two scenarios whose hazard appears later in the run (2.5 s and 1.5 s) run with the slow ones
@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow)
                                  if n in ("unprotected_left", "junction_b") else n
                                  for n in NEW])
def test_the_hazard_is_hidden_from_the_victim_and_seen_by_another(name: str) -> None:
    scenario = SCENARIOS[name]
    obs = _last_round(scenario, HIDDEN_AT[name])
    views = {v: {str(f) for f in facts} for v, facts in obs.round.views}
    victim, hazard = scenario.victim, scenario.hazard
    assert f"CanSee({victim}, {hazard})" not in views[victim]
    assert f"CanSee({WITNESS[name]}, {hazard})" in views[WITNESS[name]]
    assert f"~CanSee({victim}, {hazard})" in {str(f) for f in obs.round.rsu}
    # what the witness knows and the victim does not: the hazard's path crosses the victim's
    assert f"PathsCross({victim}, {hazard})" in views[WITNESS[name]]
    assert f"PathsCross({victim}, {hazard})" not in views[victim]
    assert set(CONTROL[name]) <= views[WITNESS[name]]


def test_a_t_junction_has_no_lanes_on_its_missing_arm() -> None:
    layout = Layout(arms=(0, 1, 3))
    net = build_network(layout)
    nodes = set(net.graph) | {b for a in net.graph.values() for b in a}
    assert not {"o2", "ir2", "il2", "x2"} & nodes
    assert set(net.graph["ir0"]) == {"il1", "il3"}  # left and right, no straight on
    assert [layout.control(k) for k in (0, 1, 3)] == ["terminating", "major", "major"]
    signed = Layout(yield_signs=(0,), arms=(0, 1, 3))
    assert [signed.control(k) for k in (0, 1, 3)] == ["yield", "through", "through"]
    assert Layout(stop_signs=(0, 1, 2, 3)).control(2) == "all_way"
    assert Layout().control(0) == "uncontrolled"


# ---- outcomes over seeds (slow: semantic rounds take seconds each) ----------------------------
@pytest.mark.slow
@pytest.mark.parametrize("name", NEW)
def test_none_collides_and_full_does_not_over_seeds(name: str) -> None:
    scenario = SCENARIOS[name]
    for seed in range(3):
        alone, _ = replay(scenario, "none", 25, seed)
        shared, _ = replay(scenario, "full", 25, seed)
        assert any(c.vehicle == scenario.victim and c.partner == scenario.hazard
                   for c in alone.collisions), (name, seed)
        assert alone.failures and alone.failures[0].vehicle == scenario.victim, (name, seed)
        assert not shared.unsafe and shared.collisions == (), (name, seed)


@pytest.mark.slow
@pytest.mark.parametrize("name", NEW)
def test_semantic_selection_is_safe_over_seeds(name: str) -> None:
    scenario = SCENARIOS[name]
    for seed in range(3):
        result, _ = replay(scenario, "semantic", 25, seed)
        assert not result.unsafe and result.collisions == (), (name, seed, result.failures)
