"""Ground truth of one round, read off highway-env: each named road user's pose, stage on its
route, intent and the path it will sweep; perception and descriptions work on these records.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from highway_env.road.road import RoadNetwork
from highway_env.vehicle.objects import RoadObject

from golsc_rules.sim.world import (
    BOX,
    SIM_HZ,
    LaneIndex,
    Pedestrian,
    Scenario,
    SceneEnv,
    crosswalk_polygon,
    route_lane,
    route_progress,
)

PATH_AHEAD = 40.0  # [m] how much of its route ahead a vehicle's path covers
PATH_STEP = 1.0  # [m] path sampling
WALK_AHEAD = 3.0  # [s] a walking pedestrian's path: where it will be within this time
WALK_STEP = 0.5  # [m] pedestrian path sampling


@dataclass(frozen=True)
class Body:
    """One named road user at one instant."""

    name: str
    sort: str
    kind: str
    position: tuple[float, float]  # [m]
    heading: float  # [rad]
    speed: float  # [m/s]
    length: float  # [m]
    width: float  # [m]
    stage: str  # approaching, inside, leaving, or "" (no route: parked, stalled, walking)
    arm: int  # the arm it comes from (-1 for pedestrians)
    turn: str  # straight, left, right ("" for pedestrians)
    lane: LaneIndex | None
    route_s: float  # [m] along its route (0 without one)
    stop_s: float  # [m] along its route: its stop point for the intersection
    path: tuple[tuple[float, float], ...]  # [m] the points it will sweep, nearest first
    controlled: bool
    in_crosswalk: bool
    walking: bool
    crashed: bool
    exit_start: tuple[float, float] | None = None  # [m] where its route's exit lane begins
    exit_heading: float = 0.0  # [rad] the exit lane's direction (exit lanes are straight)
    control: str = "uncontrolled"  # its approach: uncontrolled, all_way, stop, through
    # [s] from now to its arrival at its STOP sign's line: negative once there (remembered),
    # else its eta; None without a sign
    arrival: float | None = None

    @property
    def xy(self) -> np.ndarray:
        return np.asarray(self.position, dtype=float)

    @property
    def is_vehicle(self) -> bool:
        return self.sort != "pedestrian"

    def eta(self) -> float:
        """[s] until it reaches its stop point at its speed (inf when stopped short of it)."""
        gap = self.stop_s - self.route_s
        if gap <= 0:
            return 0.0
        return gap / self.speed if self.speed > 0.1 else float("inf")


def _eta(gap: float, speed: float) -> float:
    """[s] to cover `gap` [m] at `speed` [m/s] (inf when stopped short of it)."""
    if gap <= 0:
        return 0.0
    return gap / speed if speed > 0.1 else float("inf")


def _arm_of(heading: float) -> int:
    """The arm a vehicle heading this way comes from (inbound heading of arm k: -pi/2 + k pi/2)."""
    return int(round((heading + np.pi / 2) / (np.pi / 2))) % 4


def _path(net: RoadNetwork, route: tuple[LaneIndex, ...], s: float) -> list[tuple[float, float]]:
    out = []
    for ds in np.arange(0.0, PATH_AHEAD + PATH_STEP / 2, PATH_STEP):
        left = s + ds
        for idx in route:
            lane = net.get_lane(idx)
            if left <= lane.length:
                p = lane.position(left, 0)
                out.append((float(p[0]), float(p[1])))
                break
            left -= lane.length
    return out


def _stage(route: tuple[LaneIndex, ...], lane: LaneIndex) -> str:
    names = ("approaching", "inside", "leaving")
    for idx, name in zip(route, names):
        if idx[:2] == lane[:2]:
            return name
    return "leaving"


def body_of(env: SceneEnv, scenario: Scenario, name: str) -> Body:
    """The ground-truth record of one named actor."""
    actor, obj = scenario.actor(name), env.actors[name]
    net = env.road.network
    xy = (float(obj.position[0]), float(obj.position[1]))
    in_cw = any(_inside(np.asarray(xy), crosswalk_polygon(a, scenario.layout))
                for a in scenario.layout.crosswalks)
    planned: tuple[LaneIndex, ...] = tuple(getattr(obj, "planned", ()))
    common: dict[str, Any] = dict(name=name, sort=actor.sort, kind=actor.kind, position=xy,
                  heading=float(obj.heading), speed=float(obj.speed), length=float(obj.LENGTH),
                  width=float(obj.WIDTH), controlled=actor.controlled, in_crosswalk=in_cw,
                  crashed=bool(obj.crashed))
    if planned:
        lane = route_lane(obj)
        s = route_progress(net, planned, lane, obj.position)
        stop = scenario.layout.stop_s(actor.arm)
        out = net.get_lane(planned[-1])
        start = out.position(0.0, 0)
        arrived = getattr(obj, "arrived_at", None)
        arrival = None
        if getattr(obj, "sign_s", None) is not None:
            arrival = arrived - env.road.clock if arrived is not None else \
                _eta(stop - s, float(obj.speed))
        return Body(**common, stage=_stage(planned, lane), arm=actor.arm,
                    control=scenario.layout.control(actor.arm), arrival=arrival,
                    turn=actor.turn, lane=lane, route_s=s, stop_s=stop,
                    path=tuple(_path(net, planned, s)), walking=False,
                    exit_start=(float(start[0]), float(start[1])),
                    exit_heading=float(out.heading_at(0.0)))
    if isinstance(obj, Pedestrian):
        walking = obj.speed > 0.1 or (obj.clock < obj.walk_after)
        left = max(obj.walk_distance - obj.walked, 0.0)
        reach = min(left, obj.walk_speed * WALK_AHEAD) if obj.clock + WALK_AHEAD >= \
            obj.walk_after else 0.0
        pts = [(float(p[0]), float(p[1])) for p in (obj.position + obj.direction * d
                                                  for d in np.arange(0.0, reach + WALK_STEP / 2,
                                                                     WALK_STEP))]
        return Body(**common, stage="", arm=-1, turn="", lane=None, route_s=0.0, stop_s=0.0,
                    path=tuple(pts), walking=bool(obj.speed > 0.1) and walking)
    inside = bool(abs(xy[0]) < BOX and abs(xy[1]) < BOX)
    return Body(**common, stage="inside" if inside else "", arm=_arm_of(float(obj.heading)),
                turn=actor.turn if inside else "", lane=None, route_s=0.0, stop_s=0.0,
                path=_footprint_path(obj), walking=False)


def _footprint_path(obj: RoadObject) -> tuple[tuple[float, float], ...]:
    """A standing body sweeps only where it stands: its centre and corners."""
    pts = [obj.position, *obj.polygon()[:4]]
    return tuple((float(p[0]), float(p[1])) for p in pts)


def _inside(p: np.ndarray, poly: np.ndarray) -> bool:
    d = np.roll(poly, -1, axis=0) - poly
    c = d[:, 0] * (p[1] - poly[:, 1]) - d[:, 1] * (p[0] - poly[:, 0])
    return bool(np.all(c >= 0) or np.all(c <= 0))


@dataclass(frozen=True)
class Truth:
    """Every named road user at one instant, in the scenario's order."""

    time: float  # [s]
    bodies: tuple[Body, ...]

    def body(self, name: str) -> Body:
        return next(b for b in self.bodies if b.name == name)


def snapshot(env: SceneEnv, scenario: Scenario) -> Truth:
    """The ground truth of every actor now."""
    time = round(env.road.clock * SIM_HZ) / SIM_HZ
    return Truth(time, tuple(body_of(env, scenario, a.name) for a in scenario.actors))
