"""The replay loop: every 0.5 s of simulated time each connected vehicle perceives and describes
its view, the views make a Round, `comm.round.run_round` shares them under a strategy and budget,
and each vehicle drives by the duties it holds; the run's metrics are a frozen record.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from functools import lru_cache

import numpy as np

from golsc_rules.comm.encoder import STRATEGIES
from golsc_rules.comm.round import Context, RoundReport, make_context, run_round
from golsc_rules.errors import GolscError
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.rounds import Round, parse_round
from golsc_rules.sim import describe as D
from golsc_rules.sim.metrics import (
    NEAR_MISS,
    Collision,
    VehicleMetrics,
    collisions,
    infraction_penalty,
)
from golsc_rules.sim.perception import Sight, footprint, sensor_position, sight
from golsc_rules.sim.policy import Command, Policy, RulePolicy, apply
from golsc_rules.sim.truth import Truth, snapshot
from golsc_rules.sim.world import (
    LANE_WIDTH,
    ROUND_S,
    Building,
    RoutedVehicle,
    Scenario,
    SceneEnv,
    make_env,
    route_length,
)
from golsc_rules.syntax.source import Source

RSU_NAME = "rsu"


@dataclass(frozen=True)
class Observation:
    """One round's inputs: the descriptions (vehicles', then the roadside unit's) and the Round."""

    time: float  # [s]
    descriptions: tuple[D.Description, ...]
    round: Round
    data: str  # the round as JSON, in the corpus/rounds format


@dataclass(frozen=True)
class VehicleRun:
    metrics: VehicleMetrics
    ul_sr: float | None  # mean over the rounds that had relevant atoms
    dl_sr: float | None
    bits: int  # uplink and downlink, over the run


@dataclass(frozen=True)
class Failure:
    """Why a collision happened, as the paper's failure analysis says it: the duties the
    full-information closure held for the vehicle in the last round before the collision in
    which it lacked any, and for each the dropped atoms (and on which link) that would have
    given it. Empty `missing`: the vehicle held every duty, so sharing was not the cause."""

    vehicle: str
    partner: str
    time: float  # [s] of the collision
    round_time: float | None  # [s] the round the duties are from (None: none was lacking)
    missing: tuple[str, ...]
    needs: tuple[tuple[str, tuple[str, ...]], ...]  # duty -> "atom (uplink from v2)"

    def record(self) -> dict:
        return {"vehicle": self.vehicle, "partner": self.partner, "time": self.time,
                "round_time": self.round_time, "missing": list(self.missing),
                "needs": {duty: list(why) for duty, why in self.needs}}


def failures(hits: Sequence[Collision], reports: Sequence[RoundReport]) -> tuple[Failure, ...]:
    """The failure analysis of each collision of a controlled vehicle (`Failure`)."""
    out = []
    for hit in hits:
        before = [(i * ROUND_S, vr) for i, r in enumerate(reports) if i * ROUND_S <= hit.time
                  for vr in r.vehicles if vr.name == hit.vehicle]
        lacking = [(t, vr) for t, vr in before if vr.missing]
        if not lacking:
            if before:  # a controlled vehicle that held every duty
                out.append(Failure(hit.vehicle, hit.partner, hit.time, None, (), ()))
            continue
        t, vr = lacking[-1]
        needs = tuple((duty, tuple(f"{n.atom} ({n.link} from {n.source})" for n in why))
                      for duty, why in vr.needs)
        out.append(Failure(hit.vehicle, hit.partner, hit.time, round(t, 3), vr.missing, needs))
    return tuple(out)


@dataclass(frozen=True)
class RunResult:
    """A run's record: what the acceptance check reads, and the hazard's outcome."""

    scenario: str
    strategy: str
    budget: int | None
    seed: int
    collisions: tuple[Collision, ...]
    vehicles: tuple[VehicleRun, ...]
    rounds: int
    sim_time: float  # [s]
    min_gap: float  # [m] closest approach of the scenario's victim and hazard
    actions: tuple[tuple[str, ...], ...] = field(default=())  # per round, per vehicle
    failures: tuple[Failure, ...] = ()  # the failure analysis of each collision

    @property
    def victim_collided(self) -> bool:
        return any(c.vehicle == self.victim for c in self.collisions)

    @property
    def victim(self) -> str:
        return self.vehicles[0].metrics.name if self.vehicles else ""

    @property
    def unsafe(self) -> bool:
        """A collision of any controlled vehicle, or a near miss of the victim."""
        return bool(self.collisions) or self.min_gap < NEAR_MISS

    def record(self) -> dict:
        """The JSON record (issue 8's field names)."""
        return {"scenario": self.scenario, "strategy": self.strategy, "budget": self.budget,
                "seed": self.seed, "collisions": [asdict(c) for c in self.collisions],
                "vehicles": {v.metrics.name: {"rc": round(v.metrics.rc, 4),
                                              "ip": round(v.metrics.ip, 4),
                                              "ds": round(v.metrics.ds, 4), "ul_sr": v.ul_sr,
                                              "dl_sr": v.dl_sr, "bits": v.bits}
                             for v in self.vehicles},
                "min_gap": round(self.min_gap, 3) if np.isfinite(self.min_gap) else None,
                "rounds": self.rounds,
                "sim_time": self.sim_time,
                "failures": [f.record() for f in self.failures]}


@lru_cache(maxsize=1)
def default_context() -> tuple[Corpus, Context]:
    """The bundled corpus and its compiled context, once per process."""
    corpus, diags = load_corpus()
    if diags and any(d.severity == "error" for d in diags):
        raise GolscError(list(diags))
    return corpus, make_context(corpus)


# ---- one round's observation --------------------------------------------------------------------
def observe(env: SceneEnv, scenario: Scenario, corpus: Corpus) -> Observation:
    """Perceive, describe, parse, and make the Round of the current instant."""
    vocab = corpus.vocabulary
    truth = snapshot(env, scenario)
    static = [footprint(o) for o in env.road.objects if isinstance(o, Building)]
    polygons = {n: footprint(o) for n, o in env.actors.items()}
    sorts = {a.name: a.sort for a in scenario.actors} | {D.INTERSECTION: "intersection"}
    sights = [sight(a.name, env.actors, static) for a in scenario.actors if a.controlled]
    descs = []
    for s in sights:
        me = scenario.actor(s.observer)
        facts = D.vehicle_facts(truth, s, static + _parked(env, scenario), polygons,
                                sensor_position(env.actors[s.observer]),
                                me.arm in scenario.layout.crosswalks,
                                scenario.layout.lanes_in[me.arm])
        descs.append(D.read(corpus, s.observer, D.write(vocab, sorts, facts)))
    rsu = D.read(corpus, RSU_NAME, D.write(vocab, sorts, D.rsu_facts(truth, sights)))
    data = _round_json(scenario, truth, sorts, descs, rsu)
    rnd, diags = parse_round(Source.of(f"<{scenario.name}@{truth.time:.1f}s>", data), vocab)
    if rnd is None:
        raise GolscError(diags)
    return Observation(truth.time, (*descs, rsu), rnd, data)


def _parked(env: SceneEnv, scenario: Scenario) -> list[np.ndarray]:
    return [footprint(env.actors[a.name]) for a in scenario.actors if a.kind == "parked_truck"]


def _round_json(scenario: Scenario, truth: Truth, sorts: dict[str, str],
                descs: Sequence[D.Description], rsu: D.Description) -> str:
    obj = {"name": f"{scenario.name} at {truth.time:.1f} s", "entities": sorts,
           "views": {d.owner: [str(f) for f in d.facts] for d in descs},
           "rsu": [str(f) for f in rsu.facts]}
    return json.dumps(obj, indent=1)


# ---- the loop -----------------------------------------------------------------------------------
def stop_point(scenario: Scenario, vehicle: RoutedVehicle, name: str) -> float | None:
    """[m] along the route: the vehicle's stop point while its front is still before it."""
    s = scenario.layout.stop_s(scenario.actor(name).arm)
    front = vehicle.route_s() + vehicle.LENGTH / 2
    return s if front < s - vehicle.STOP_MARGIN else None


def drive(env: SceneEnv, scenario: Scenario, report: RoundReport, policy: Policy,
          descs: Sequence[D.Description]) -> tuple[str, ...]:
    """Each controlled vehicle's command from the duties it holds, applied."""
    texts = {d.owner: d.text for d in descs}
    out = []
    for vr in report.vehicles:
        vehicle = env.actors[vr.name]
        assert isinstance(vehicle, RoutedVehicle)
        command: Command = policy.decide(vr.name, vr.holds, texts.get(vr.name, ""))
        apply(command, vehicle, stop_point(scenario, vehicle, vr.name))
        out.append(command.action)
    return tuple(out)


def replay(scenario: Scenario, strategy: str, budget: int | None = 25, seed: int = 0,
           policy: Policy | None = None, keep_rounds: bool = False,
           frames: Callable[[SceneEnv], None] | None = None
           ) -> tuple[RunResult, tuple[Observation, ...]]:
    """Run one scenario under a strategy and budget; the same arguments give the same result.
    `frames`, when given, is called with the env (made to render) at the start of every round
    and once at the end (`render.Film` makes an animation of it)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; the strategies are "
                         f"{', '.join(STRATEGIES)}")
    corpus, ctx = default_context()
    policy = policy or RulePolicy()
    env = make_env(scenario, seed, render=frames is not None)
    road = env.road
    if scenario.hazard:
        road.watch = [(env.actors[scenario.victim], env.actors[scenario.hazard])]
        road.min_gap = [float("inf")]
    controlled = [a.name for a in scenario.actors if a.controlled]
    reports: list[RoundReport] = []
    actions: list[tuple[str, ...]] = []
    outside = dict.fromkeys(controlled, 0)
    progress = dict.fromkeys(controlled, 0.0)  # [m] a crash can push a vehicle off its route
    kept: list[Observation] = []
    steps = int(round(scenario.duration / ROUND_S))
    for i in range(steps):
        if frames is not None:
            frames(env)
        obs = observe(env, scenario, corpus)
        if keep_rounds:
            kept.append(obs)
        report = run_round(ctx, obs.round, strategy, budget, seed * 1000 + i)
        reports.append(report)
        actions.append(drive(env, scenario, report, policy, obs.descriptions))
        for name in controlled:
            vehicle = env.actors[name]
            assert isinstance(vehicle, RoutedVehicle)
            outside[name] += int(_outside(vehicle))
            progress[name] = max(progress[name], vehicle.route_s())
        env.step(None)
        if all(_finished(env.actors[n]) for n in controlled):  # type: ignore[arg-type]
            break
    if frames is not None:
        frames(env)
        env.close()
    rounds = len(reports)
    hits = collisions(env, scenario, road.contacts)
    vehicles = tuple(_vehicle_run(env, n, hits, reports, outside[n] / max(rounds, 1),
                                  progress[n]) for n in controlled)
    gap = road.min_gap[0] if road.min_gap else float("inf")
    result = RunResult(scenario.name, strategy, budget, seed, hits, vehicles, rounds,
                       round(rounds * ROUND_S, 3), float(gap), tuple(actions),
                       failures(hits, reports))
    return result, tuple(kept)


def _outside(v: RoutedVehicle) -> bool:
    lane = v.road.network.get_lane(v.target_lane_index)
    return bool(abs(lane.local_coordinates(v.position)[1]) > LANE_WIDTH / 2)


def _finished(v: RoutedVehicle) -> bool:
    return bool(v.crashed or v.route_s() >= route_length(v.road.network, v.planned) - 1.0)


def _vehicle_run(env: SceneEnv, name: str, hits: Sequence[Collision],
                 reports: Sequence[RoundReport], outside_fraction: float, best: float
                 ) -> VehicleRun:
    v = env.actors[name]
    assert isinstance(v, RoutedVehicle)
    rc = min(max(best, v.route_s()) / route_length(env.road.network, v.planned), 1.0)
    mine = [h.partner_type for h in hits if h.vehicle == name]
    ip = infraction_penalty(mine, 0, int(v.ran_stop), outside_fraction)
    per = [vr for r in reports for vr in r.vehicles if vr.name == name]
    ul = [vr.ul_sr for vr in per if vr.ul_sr is not None]
    dl = [vr.dl_sr for vr in per if vr.dl_sr is not None]
    metrics = VehicleMetrics(name, round(rc, 6), round(ip, 6), round(rc * ip, 6), len(mine), 0,
                             int(v.ran_stop), round(outside_fraction * len(per) * ROUND_S, 3))
    return VehicleRun(metrics, round(float(np.mean(ul)), 4) if ul else None,
                      round(float(np.mean(dl)), 4) if dl else None,
                      sum(vr.bits for vr in per))


def sights_of(env: SceneEnv, scenario: Scenario) -> tuple[Sight, ...]:
    """Every connected vehicle's sight now (for tests and pictures)."""
    static = [footprint(o) for o in env.road.objects if isinstance(o, Building)]
    return tuple(sight(a.name, env.actors, static) for a in scenario.actors if a.controlled)
