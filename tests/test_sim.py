"""The simulator layer on real highway-env: perception, descriptions, policy, metrics, replays."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from golsc_rules.cli.replay_cmd import record_text, register, replay_command
from golsc_rules.ir.rounds import load_round

from golsc_rules.sim import describe as D
from golsc_rules.sim.metrics import infraction_penalty
from golsc_rules.sim.perception import blocked, footprint, sensor_position, sight
from golsc_rules.sim.policy import Command, RulePolicy
from golsc_rules.sim.replay import default_context, observe, replay, sights_of
from golsc_rules.sim.scenarios import SCENARIOS
from golsc_rules.sim.truth import snapshot
from golsc_rules.sim.world import Actor, Layout, Scenario, make_env

CROSSING = SCENARIOS["crossing_occluded"]
PEDESTRIAN = SCENARIOS["pedestrian_truck"]
LEFT_TURN = SCENARIOS["left_turn_truck"]
STOPPED = SCENARIOS["stopped_hidden"]
ALL_WAY = SCENARIOS["all_way_stop"]
CUT = {"left_turn_truck": 9.0, "stopped_hidden": 11.0, "all_way_stop": 10.0}  # [s] after each hazard


def short(scenario: Scenario, duration: float = 9.0) -> Scenario:
    """The scenario cut after its hazard (the default test run must stay fast)."""
    return dataclasses.replace(scenario, duration=duration)


# ---- perception --------------------------------------------------------------------------------
def test_a_car_behind_a_parked_truck_is_not_seen() -> None:
    behind = Scenario("t", "t", Layout(), (
        Actor("v1", "car", controlled=True, arm=0, s0=40.0),
        Actor("t1", "parked_truck", start=(2.0, 50.0), heading=-np.pi / 2),
        Actor("v2", "car", controlled=True, arm=0, s0=80.0),
        Actor("v3", "car", controlled=True, arm=2, s0=75.0)))
    env = make_env(behind, 0)
    seen = {s.observer: s for s in sights_of(env, behind)}
    assert "v2" in seen["v1"].hidden and "t1" in seen["v1"].seen
    assert "v1" in seen["v2"].hidden  # the truck hides both ways
    assert "v2" in seen["v3"].seen  # from the north nothing is in the way


def test_sight_lines_cross_footprints() -> None:
    square = np.array([[[4.0, -1.0], [6.0, -1.0], [6.0, 1.0], [4.0, 1.0]]])
    points = np.array([[10.0, 0.0], [10.0, 5.0], [5.0, 0.0]])
    assert blocked(np.zeros(2), points, square).tolist() == [True, False, True]


def test_the_crossing_vehicles_cannot_see_each_other_on_the_approach() -> None:
    env = make_env(CROSSING, 0)
    for _ in range(6):
        env.step(None)
    v1 = sight("v1", env.actors, [footprint(o) for o in env.road.objects
                                  if type(o).__name__ == "Building"])
    assert "v2" in v1.hidden and "v2" not in v1.seen


# ---- descriptions ------------------------------------------------------------------------------
def test_descriptions_parse_to_exactly_the_facts_stated() -> None:
    corpus, _ = default_context()
    env = make_env(PEDESTRIAN, 0)
    for _ in range(10):
        env.step(None)
    truth = snapshot(env, PEDESTRIAN)
    s = sight("v2", env.actors, [])
    polygons = {n: footprint(o) for n, o in env.actors.items()}
    facts = D.vehicle_facts(truth, s, [], polygons, sensor_position(env.actors["v2"]), False, 1)
    sorts = {a.name: a.sort for a in PEDESTRIAN.actors} | {D.INTERSECTION: "intersection"}
    text = D.write(corpus.vocabulary, sorts, facts)
    desc = D.read(corpus, "v2", text)
    parsed = {(f.atom.pred, f.atom.args, f.negated) for f in desc.facts}
    assert parsed == set(facts)
    assert "It is not the case that v2 is stopped." in text or "V2 is stopped." in text
    assert len(desc.facts) > 20  # views hold many facts that do not matter to the hazard


def test_a_round_is_built_from_the_views_and_the_roadside_unit() -> None:
    corpus, _ = default_context()
    env = make_env(CROSSING, 0)
    for _ in range(8):
        env.step(None)
    obs = observe(env, CROSSING, corpus)
    assert obs.round.vehicles == ("v1", "v2", "v3")
    rsu = {str(f) for f in obs.round.rsu}
    assert "~CanSee(v1, v2)" in rsu
    v3 = {str(f) for f in dict(obs.round.views)["v3"]}
    assert {"ArrivedSameTime(v1, v2)", "OnRightOf(v2, v1)", "PathsCross(v1, v2)"} <= v3


# ---- policy and metrics ------------------------------------------------------------------------
@pytest.mark.parametrize(("duties", "action", "cap"), [
    ((), "go", float("inf")),
    (("MustScan(v1)", "ShouldCreep(v1)"), "go", float("inf")),
    (("MustDriveAtMost15mph(v1)",), "slow", 15 * 0.44704),
    (("MustSlow(v1)", "MustDriveAtMost15mph(v1)"), "slow", 4.0),
    (("MustYield(v1, v2)", "MustSlow(v1)"), "stop", 0.0),
    (("MustStop(v1)",), "stop", 0.0),
    (("MustNotOvertake(v1, t1)",), "keep", float("inf")),
    (("MustYield(v2, v1)",), "go", float("inf")),  # another vehicle's duty
    (("MustStop(v10)",), "go", float("inf")),  # v10 is not v1
    (("MustStop(v1)", "MayProceed(v1)"), "go", float("inf")),  # RW-012c after the stop
    (("MustStop(v1)", "MustYield(v1, v2)", "MayProceed(v1)"), "stop", 0.0),
])
def test_policy_table(duties: tuple[str, ...], action: str, cap: float) -> None:
    command = RulePolicy().decide("v1", duties)
    assert (command.action, command.cap) == (action, cap)


def test_a_permission_releases_the_stop_duty_once_and_no_yield() -> None:
    policy = RulePolicy()
    assert policy.decide("v1", ("MustStop(v1)",)).action == "stop"
    assert policy.decide("v1", ("MustStop(v1)", "MayProceed(v1)")).action == "go"
    # moving again it is no longer Stopped, so RW-012c is gone: the released stop stays done
    assert policy.decide("v1", ("MustStop(v1)",)).action == "go"
    assert policy.decide("v1", ("MustStop(v1)", "MustYield(v1, v2)")).action == "stop"
    assert policy.decide("v2", ("MustStop(v2)",)).action == "stop"


def test_infraction_penalty_arithmetic() -> None:
    assert infraction_penalty([], 0, 0, 0.0) == 1.0
    assert infraction_penalty(["pedestrian"], 0, 0, 0.0) == 0.5
    assert infraction_penalty(["vehicle", "large_vehicle"], 0, 0, 0.0) == pytest.approx(0.36)
    assert infraction_penalty(["static"], 1, 1, 0.25) == pytest.approx(0.65 * 0.7 * 0.8 * 0.75)


# ---- replays -----------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", [CROSSING, PEDESTRIAN, LEFT_TURN, STOPPED, ALL_WAY],
                         ids=lambda s: s.name)
def test_none_collides_and_full_does_not(scenario: Scenario) -> None:
    cut = CUT.get(scenario.name, 9.0)
    alone, _ = replay(short(scenario, cut), "none", 25, 0)
    shared, _ = replay(short(scenario, cut), "full", 25, 0)
    assert any(c.vehicle == scenario.victim and c.partner == scenario.hazard
               for c in alone.collisions)
    # the failure analysis names a duty the victim lacked and another vehicle's dropped atom
    why = [f for f in alone.failures if f.vehicle == scenario.victim]
    assert why and why[0].missing and why[0].round_time is not None
    assert why[0].round_time <= why[0].time
    assert any("uplink from" in n and not n.endswith(f"from {scenario.victim})")
               for _, needs in why[0].needs for n in needs), why[0]
    assert alone.record()["failures"][0]["missing"] == list(alone.failures[0].missing)
    assert shared.collisions == () and shared.min_gap > 0.5 and shared.failures == ()
    victim = next(v for v in shared.vehicles if v.metrics.name == scenario.victim)
    assert victim.ul_sr == 1.0 and victim.metrics.ds > 0


def test_the_all_way_stop_tie_is_stated_only_by_the_vehicle_that_saw_both_arrive() -> None:
    _, kept = replay(short(ALL_WAY, 6.5), "none", 25, 0, keep_rounds=True)
    views = {v: {str(f) for f in facts} for v, facts in kept[-1].round.views}
    assert {"AtAllWayStop(v1)", "FacesStopSign(v1)", "Stopped(v1)", "ArrivedSameTime(v1, v2)",
            "OnRightOf(v2, v1)", "PathsCross(v1, v2)", "ArrivedBefore(v2, v3)"} <= views["v3"]
    assert "CanSee(v1, v2)" not in views["v1"] and "ArrivedSameTime(v1, v2)" not in views["v1"]
    assert "AtUncontrolledIntersection(v1)" not in views["v1"]
    assert {"~CanSee(v1, v2)", "~CanSee(v2, v1)"} <= {str(f) for f in kept[-1].round.rsu}


class _AlwaysGo:
    def decide(self, vehicle: str, duties: Sequence[str], description: str = "") -> Command:
        return Command("go")


def test_running_a_stop_sign_is_an_infraction() -> None:
    ran, _ = replay(short(ALL_WAY, 5.0), "none", 25, 0, policy=_AlwaysGo())
    v1 = next(v.metrics for v in ran.vehicles if v.metrics.name == "v1")
    assert v1.stop_signs == 1 and v1.ip == pytest.approx(0.8 * 0.6 ** v1.collisions)
    stopped, _ = replay(short(ALL_WAY, 5.0), "none", 25, 0)
    assert all(v.metrics.stop_signs == 0 for v in stopped.vehicles)


def test_same_seed_same_record() -> None:
    a, _ = replay(short(CROSSING, 6.0), "uniform", 10, 3)
    b, _ = replay(short(CROSSING, 6.0), "uniform", 10, 3)
    assert a == b and a.record() == b.record()


@pytest.mark.slow
@pytest.mark.parametrize("scenario", list(SCENARIOS.values()), ids=lambda s: s.name)
def test_hazard_over_seeds(scenario: Scenario) -> None:
    for seed in range(5):
        alone, _ = replay(scenario, "none", 25, seed)
        shared, _ = replay(scenario, "full", 25, seed)
        assert alone.unsafe, (scenario.name, seed)
        assert not shared.unsafe, (scenario.name, seed)


@pytest.mark.slow
@pytest.mark.parametrize("scenario", list(SCENARIOS.values()), ids=lambda s: s.name)
def test_semantic_selection_keeps_every_vehicle_safe(scenario: Scenario) -> None:
    """The paper's claim, end to end: under k = 25 the semantic encoder avoids every collision
    that full information avoids, with the issue's selection rates (uplink >= 95%, downlink
    >= 98%: the means over the run's vehicles; measured per vehicle, the lowest is 94.6%, v3 of
    all_way_stop, docs/replay.md)."""
    for seed in range(2):
        result, _ = replay(scenario, "semantic", 25, seed)
        assert not result.collisions and not result.unsafe, (scenario.name, seed)
        up = [v.ul_sr for v in result.vehicles if v.ul_sr is not None]
        down = [v.dl_sr for v in result.vehicles if v.dl_sr is not None]
        assert up and sum(up) / len(up) >= 0.95 and min(up) >= 0.9, (scenario.name, seed, up)
        assert down and sum(down) / len(down) >= 0.98, (scenario.name, seed, down)


# ---- the new pre-crash scenarios ---------------------------------------------------------------
def test_an_actor_can_start_inside_the_box_on_its_turn() -> None:
    env = make_env(LEFT_TURN, 0)
    t1 = env.actors["t1"]
    assert t1.lane_index == ("o2", "ir2", 0) and t1.route_s() == pytest.approx(100.0)
    inside = dataclasses.replace(LEFT_TURN, actors=tuple(
        dataclasses.replace(a, s0=106.0) if a.name == "t1" else a for a in LEFT_TURN.actors))
    t1 = make_env(inside, 0).actors["t1"]
    assert t1.lane_index == ("ir2", "il3", 0) and t1.route_s() == pytest.approx(106.0, abs=0.01)


def test_only_the_truck_ahead_knows_there_is_no_room_to_clear() -> None:
    corpus, _ = default_context()
    env = make_env(STOPPED, 0)
    for _ in range(4):
        env.step(None)
    obs = observe(env, STOPPED, corpus)
    views = {v: {str(f) for f in facts} for v, facts in obs.round.views}
    assert "NoRoomToClear(v1)" in views["t1"] and "CanSee(t1, s1)" in views["t1"]
    assert "NoRoomToClear(v1)" not in views["v1"] and "CanSee(v1, s1)" not in views["v1"]


# ---- the replay command ------------------------------------------------------------------------
def _cli() -> typer.Typer:
    app = typer.Typer()

    @app.callback()
    def main() -> None:
        """golsc-rules (the replay command alone)."""

    register(app)
    return app


def test_replay_command_writes_records_and_rounds(tmp_path: Path) -> None:
    res = CliRunner().invoke(_cli(), ["replay", "stopped_hidden", "--strategy", "none,full",
                                      "--budget", "5,25", "--seeds", "1", "--duration", "11",
                                      "--out", str(tmp_path), "--format", "json"])
    assert res.exit_code == 0, res.output
    records = json.loads(res.output)
    assert [(r["strategy"], r["budget"]) for r in records] == [
        ("none", 5), ("none", 25), ("full", 5), ("full", 25)]
    files = sorted(p.name for p in (tmp_path / "records").iterdir())
    assert files == ["stopped_hidden__full__k25__s0.json", "stopped_hidden__full__k5__s0.json",
                     "stopped_hidden__none__k25__s0.json", "stopped_hidden__none__k5__s0.json"]
    alone = json.loads((tmp_path / "records" / files[2]).read_text())
    assert {"scenario", "strategy", "budget", "seed", "collisions", "vehicles"} <= set(alone)
    assert alone["collisions"][0] | {"time": 0} == {"vehicle": "v1", "partner": "s1",
                                                     "partner_type": "vehicle", "time": 0}
    assert set(alone["vehicles"]["v1"]) >= {"rc", "ip", "ds", "ul_sr", "dl_sr", "bits"}
    assert alone["vehicles"]["v1"]["ip"] == 0.6 and records[2]["collisions"] == []
    rounds = sorted((tmp_path / "rounds" / "stopped_hidden__full__k5__s0").iterdir())
    assert len(rounds) == records[2]["rounds"] == 22
    corpus, _ = default_context()
    rnd, diags = load_round(rounds[3], corpus.vocabulary)
    assert rnd is not None and not diags and rnd.vehicles == ("v1", "t1")
    # the same seed gives the same record, byte for byte
    again = replay_command(["stopped_hidden"], ["none"], [25], 1, duration=11.0)
    assert record_text(again[0]) == (tmp_path / "records" / files[2]).read_text()


@pytest.mark.parametrize(("args", "message"), [
    (["nosuch"], "the scenarios are: crossing_occluded, pedestrian_truck, left_turn_truck"),
    (["all", "--strategy", "bogus"], "the strategies are: semantic, uniform, premise"),
    (["all", "--budget", "five"], "--budget takes non-negative integers"),
])
def test_replay_command_usage_errors(args: list[str], message: str) -> None:
    res = CliRunner().invoke(_cli(), ["replay", *args])
    assert res.exit_code == 2 and message in res.output and res.exception is not None
    assert "Traceback" not in res.output
