"""The simulated world: an unsignalised four-way intersection built on highway-env, with the road
users highway-env lacks (pedestrians, parked trucks, buildings) and a road that records collisions.

Frame: x east, y south (highway-env's screen frame), the intersection centred at the origin. Arm
k = 0 south, 1 west, 2 north, 3 east; nodes o{k} (start of the inbound lanes), ir{k} (the box
entry), il{k} (the box exit), x{k} (end of the outbound lanes). Traffic keeps right.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from highway_env.envs.common.abstract import AbstractEnv
from highway_env.envs.common.observation import ObservationType
from highway_env.road.lane import AbstractLane, CircularLane, LineType, StraightLane
from highway_env.road.road import Road, RoadNetwork
from highway_env.vehicle.behavior import IDMVehicle
from highway_env.vehicle.controller import ControlledVehicle
from highway_env.vehicle.kinematics import Vehicle
from highway_env.vehicle.objects import Obstacle, RoadObject
from gymnasium import spaces

from golsc_rules.sim.perception import polygon_gap

LaneIndex = tuple[str, str, int]

LANE_WIDTH = 4.0  # [m]
BOX = 12.0  # [m] half-size of the intersection box (box edge = stop line of every arm)
ARM = 100.0  # [m] length of every arm beyond the box
SPEED_LIMIT = 10.0  # [m/s] posted limit on every lane (36 km/h, a residential street)
CROSSWALK_NEAR = 0.5  # [m] from the box edge to the near side of an arm's crosswalk
CROSSWALK_WIDTH = 3.0  # [m]
LIMIT_LINE = 2.0  # [m] before the crosswalk: the stop point of an arm that has one
SIM_HZ = 20  # [Hz] simulation frames per second (collision checks run per frame)
ROUND_S = 0.5  # [s] one communication round and policy decision
TURNS = ("straight", "left", "right")
SORTS = {"car": "vehicle", "truck": "large_vehicle", "parked_truck": "large_vehicle",
         "stalled_car": "vehicle", "pedestrian": "pedestrian"}


# ---- the layout ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Layout:
    """Lanes per arm (inbound, outbound), and which arms have a crosswalk."""

    lanes_in: tuple[int, int, int, int] = (1, 1, 1, 1)
    lanes_out: tuple[int, int, int, int] = (1, 1, 1, 1)
    crosswalks: tuple[int, ...] = ()
    stop_signs: tuple[int, ...] = ()  # arms whose approach has a STOP sign at its stop line
    yield_signs: tuple[int, ...] = ()  # arms whose approach has a YIELD sign
    arms: tuple[int, ...] = (0, 1, 2, 3)  # the arms that exist (three: a T junction)

    def control(self, arm: int) -> str:
        """How an arm's approach is controlled: "uncontrolled" (no sign anywhere), "all_way"
        (a STOP sign on every arm), "stop" (a STOP sign here, not on every arm), "yield" (a
        YIELD sign here), "through" (no sign here, signs on a cross road); at a T junction
        without signs, "terminating" (the arm facing the missing one) or "major"."""
        if arm in self.yield_signs:
            return "yield"
        if self.stop_signs and arm in self.stop_signs:
            return "all_way" if set(self.stop_signs) >= set(self.arms) else "stop"
        if self.stop_signs or self.yield_signs:
            return "through"
        if len(self.arms) == 3:
            return "terminating" if (arm + 2) % 4 not in self.arms else "major"
        return "uncontrolled"

    def stop_s(self, arm: int) -> float:
        """[m] along an arm's inbound lane: where a vehicle stops for the intersection."""
        back = CROSSWALK_NEAR + CROSSWALK_WIDTH + LIMIT_LINE if arm in self.crosswalks else 0.0
        return ARM - back


def rot(points: np.ndarray, arm: int) -> np.ndarray:
    """Points of the arm-0 (south) frame rotated to arm `arm` (a quarter turn per arm)."""
    phi = arm * np.pi / 2
    c, s = np.cos(phi), np.sin(phi)
    return np.asarray(points, dtype=float) @ np.array([[c, s], [-s, c]])


def _lane_x(j: int) -> float:
    return (j + 0.5) * LANE_WIDTH


def build_network(layout: Layout) -> RoadNetwork:
    """Arms, then the connectors through the box: straight from every inbound lane, left turns
    from the innermost lane, right turns from the outermost."""
    net = RoadNetwork()
    c, s, n = LineType.CONTINUOUS_LINE, LineType.STRIPED, LineType.NONE
    for k in layout.arms:
        for j in range(layout.lanes_in[k]):
            a, b = rot(np.array([[_lane_x(j), BOX + ARM], [_lane_x(j), BOX]]), k)
            lines = (c if j == 0 else s, c if j == layout.lanes_in[k] - 1 else n)
            net.add_lane(f"o{k}", f"ir{k}", StraightLane(a, b, line_types=lines,
                                                         speed_limit=SPEED_LIMIT, priority=1))
        for j in range(layout.lanes_out[k]):
            a, b = rot(np.array([[-_lane_x(j), BOX], [-_lane_x(j), BOX + ARM]]), k)
            lines = (n if j == 0 else s, c if j == layout.lanes_out[k] - 1 else n)
            net.add_lane(f"il{k}", f"x{k}", StraightLane(a, b, line_types=lines,
                                                         speed_limit=SPEED_LIMIT, priority=1))
    for k in layout.arms:
        _connectors(net, layout, k)
    return net


def _connectors(net: RoadNetwork, layout: Layout, k: int) -> None:
    none = (LineType.NONE, LineType.NONE)
    phi = k * np.pi / 2
    if (k + 2) % 4 in layout.arms:
        for j in range(layout.lanes_in[k]):
            a, b = rot(np.array([[_lane_x(j), BOX], [_lane_x(j), -BOX]]), k)
            net.add_lane(f"ir{k}", f"il{(k + 2) % 4}",
                         StraightLane(a, b, line_types=none, speed_limit=SPEED_LIMIT,
                                      priority=1))
    left_c = rot(np.array([[-BOX, BOX]]), k)[0]
    if (k + 1) % 4 in layout.arms:
        net.add_lane(f"ir{k}", f"il{(k + 1) % 4}",
                     CircularLane(left_c, BOX + _lane_x(0), phi, phi - np.pi / 2,
                                  clockwise=False, line_types=none, speed_limit=SPEED_LIMIT,
                                  priority=1))
    outer = layout.lanes_in[k] - 1
    right_c = rot(np.array([[BOX, BOX]]), k)[0]
    if (k + 3) % 4 in layout.arms:
        net.add_lane(f"ir{k}", f"il{(k + 3) % 4}",
                     CircularLane(right_c, BOX - _lane_x(outer), phi + np.pi,
                                  phi + 1.5 * np.pi, clockwise=True, line_types=none,
                                  speed_limit=SPEED_LIMIT, priority=1))


def turn_target(arm: int, turn: str) -> int:
    """The arm a turn leads to (with y pointing south, a vehicle's left is the next arm)."""
    return (arm + {"straight": 2, "left": 1, "right": 3}[turn]) % 4


def route_for(layout: Layout, arm: int, lane: int, turn: str) -> tuple[LaneIndex, ...]:
    """The explicit route (every lane id given) from an inbound lane through a turn."""
    to = turn_target(arm, turn)
    conn = lane if turn == "straight" else 0
    out = min(lane, layout.lanes_out[to] - 1) if turn == "straight" else \
        (0 if turn == "left" else layout.lanes_out[to] - 1)
    return ((f"o{arm}", f"ir{arm}", lane), (f"ir{arm}", f"il{to}", conn),
            (f"il{to}", f"x{to}", out))


def crosswalk_polygon(arm: int, layout: Layout) -> np.ndarray:
    """The 4 corners of an arm's crosswalk, across both directions of the arm."""
    near, far = BOX + CROSSWALK_NEAR, BOX + CROSSWALK_NEAR + CROSSWALK_WIDTH
    left, right = -layout.lanes_out[arm] * LANE_WIDTH, layout.lanes_in[arm] * LANE_WIDTH
    return rot(np.array([[left, near], [right, near], [right, far], [left, far]]), arm)


# ---- the actors ---------------------------------------------------------------------------------
@dataclass(frozen=True)
class Actor:
    """One road user of a scenario. Vehicles drive a route from `s0` [m] along it (past the
    first lane: already in the box); pedestrians walk from `start` along `heading`; parked
    trucks and stalled cars stand still."""

    name: str
    kind: str  # car, truck, parked_truck, stalled_car, pedestrian
    controlled: bool = False
    arm: int = 0
    lane: int = 0
    turn: str = "straight"
    s0: float = 0.0  # [m] along the route (past its first lane: already in the box)
    speed: float = 0.0  # [m/s] initial speed
    cruise: float = 8.0  # [m/s] the speed it keeps when nothing restricts it
    start: tuple[float, float] = (0.0, 0.0)  # [m] pedestrians, parked and stalled vehicles
    heading: float = 0.0  # [rad]
    walk_after: float = 0.0  # [s] a pedestrian stands at the curb until then
    walk_speed: float = 1.4  # [m/s]
    walk_distance: float = 0.0  # [m] then it stops
    jitter: float = 0.0  # [m] seeded perturbation of s0 (start for pedestrians: walk_after in s)

    @property
    def sort(self) -> str:
        return SORTS[self.kind]


@dataclass(frozen=True)
class Block:
    """A static occluder that is not a road user (a building, a hedge): hides, and collides."""

    center: tuple[float, float]  # [m]
    length: float  # [m]
    width: float  # [m]
    heading: float = 0.0  # [rad]


@dataclass(frozen=True)
class Scenario:
    """A fixed layout, its actors, its static occluders, and what it is for."""

    name: str
    title: str
    layout: Layout
    actors: tuple[Actor, ...]
    blocks: tuple[Block, ...] = ()
    duration: float = 14.0  # [s]
    victim: str = "v1"  # the vehicle that cannot see the hazard
    hazard: str = ""  # the road user it cannot see
    rules: tuple[str, ...] = ()  # corpus rules the scenario exercises

    def actor(self, name: str) -> Actor:
        return next(a for a in self.actors if a.name == name)


# ---- road users highway-env lacks -------------------------------------------------------------
class RoutedVehicle(ControlledVehicle):
    """A connected vehicle: follows its planned route at the speed its policy sets, with bounded
    acceleration and braking (highway-env's P-law alone brakes at 15 m/s2 from 9 m/s)."""

    MAX_ACCEL = 2.5  # [m/s2]
    MAX_BRAKE = 6.0  # [m/s2] an emergency stop on a dry road
    COMFORT_BRAKE = 3.0  # [m/s2] how a planned stop at a line is made
    STOP_MARGIN = 0.5  # [m] the front bumper stops this far before the stop point
    AT_LINE = 2.0  # [m] a front this close before a stop line has arrived at it
    STOPPED = 0.1  # [m/s] the vocabulary's Stopped

    def __init__(self, road: Road, position: Any, heading: float = 0, speed: float = 0,
                 route: list[LaneIndex] | None = None, cruise: float = 8.0,
                 planned: tuple[LaneIndex, ...] | None = None) -> None:
        super().__init__(road, position, heading, speed, route=route, target_speed=speed)
        self.planned: tuple[LaneIndex, ...] = planned or tuple(route or ())
        self.cruise = cruise
        self.speed_cap = cruise  # [m/s] set by the policy
        self.stop_s: float | None = None  # [m] along the route: stop the front there (policy)
        self.target_speed = speed
        self.sign_s: float | None = None  # [m] along the route: its STOP sign's line, if any
        self.arrived_at: float | None = None  # [s] when its front reached the sign's line
        self.made_stop = False  # it stopped at the sign's line before crossing it
        self.ran_stop = False  # it crossed the sign's line without having stopped

    def track_line(self, clock: float) -> None:
        """Arrival at a STOP sign's line, the stop made there, or the sign run (per frame)."""
        if self.sign_s is None:
            return
        front = self.route_s() + self.LENGTH / 2
        if self.arrived_at is None and front >= self.sign_s - self.AT_LINE:
            self.arrived_at = round(clock, 6)
        if front <= self.sign_s and self.speed < self.STOPPED and self.arrived_at is not None:
            self.made_stop = True
        if front > self.sign_s and not self.made_stop:
            self.ran_stop = True

    def route_s(self) -> float:
        """[m] travelled along the planned route (lanes left behind, then the current one)."""
        return route_progress(self.road.network, self.planned, route_lane(self), self.position)

    def act(self, action: dict | str | None = None) -> None:
        target = self.speed_cap
        if self.stop_s is not None:
            front = self.route_s() + self.LENGTH / 2
            gap = max(self.stop_s - self.STOP_MARGIN - front, 0.0)
            # the P-law lags the profile v = sqrt(2 a d) by a / KP_A: lead it by that much
            profile = np.sqrt(2 * self.COMFORT_BRAKE * gap) - self.COMFORT_BRAKE / self.KP_A
            target = min(target, max(float(profile), 0.0))
        self.target_speed = target
        super().act(action)

    def speed_control(self, target_speed: float) -> float:
        acc = self.KP_A * (target_speed - self.speed)
        return float(np.clip(acc, -self.MAX_BRAKE, self.MAX_ACCEL))


class BackgroundCar(IDMVehicle):
    """Background traffic: IDM along a fixed route, no lane changes. The IDM constants are set
    here because IntersectionEnv overwrites IDMVehicle's class attributes (notes, section 6)."""

    ACC_MAX = 6.0  # [m/s2]
    COMFORT_ACC_MAX = 3.0  # [m/s2]
    COMFORT_ACC_MIN = -5.0  # [m/s2]
    DISTANCE_WANTED = 10.0  # [m] centre to centre (IDM ignores the leader's length)
    TIME_WANTED = 1.5  # [s]
    DELTA = 4.0  # []


class Truck(BackgroundCar):
    """A moving truck; class attributes, since `diagonal` is computed in __init__."""

    LENGTH = 12.0  # [m]
    WIDTH = 2.6  # [m]
    DISTANCE_WANTED = 14.0  # [m] centre to centre: its own half length more


class ConnectedTruck(RoutedVehicle):
    """A truck that is a connected, rule-following vehicle."""

    LENGTH = 12.0  # [m]
    WIDTH = 2.6  # [m]


class ParkedTruck(Obstacle):
    """A truck parked at the kerb: a road user that hides what is behind it, and collides."""

    LENGTH = 12.0  # [m]
    WIDTH = 2.6  # [m]


class StalledCar(Vehicle):
    """A car that stands still (broken down, or waiting): it never accelerates."""

    def act(self, action: dict | str | None = None) -> None:
        self.action = {"steering": 0.0, "acceleration": -self.speed}


class Building(Obstacle):
    """A building at a corner: hides, collides, is no road user (the vocabulary has no sort)."""

    def __init__(self, road: Road, block: Block) -> None:
        self.LENGTH, self.WIDTH = block.length, block.width  # before __init__: the diagonal
        super().__init__(road, block.center, block.heading)


class Pedestrian(Vehicle):
    """A pedestrian: waits at the kerb, then walks straight at a constant pace for a distance.
    A vehicle for highway-env, so it collides and IDM traffic brakes for it."""

    LENGTH = 0.8  # [m]
    WIDTH = 0.8  # [m]

    def __init__(self, road: Road, position: Any, heading: float, walk_after: float,
                 walk_speed: float, walk_distance: float) -> None:
        super().__init__(road, position, heading, 0.0)
        self.walk_after, self.walk_speed, self.walk_distance = walk_after, walk_speed, walk_distance
        self.clock = 0.0  # [s]
        self.walked = 0.0  # [m]

    def act(self, action: dict | str | None = None) -> None:
        self.action = {"steering": 0.0, "acceleration": 0.0}

    def step(self, dt: float) -> None:
        if not self.crashed:
            walking = self.clock >= self.walk_after and self.walked < self.walk_distance
            self.speed = self.walk_speed if walking else 0.0
            self.walked += self.speed * dt
        self.clock += dt
        super().step(dt)


def route_lane(obj: RoadObject) -> LaneIndex:
    """The lane of its route a vehicle is on. Where lanes meet (a box entry, a fork) the
    closest lane can be another connector for a frame; the lane it steers for is then used."""
    planned = {idx[:2] for idx in getattr(obj, "planned", ())}
    lane: LaneIndex = obj.lane_index
    target = getattr(obj, "target_lane_index", None)
    if lane[:2] not in planned and target is not None and target[:2] in planned:
        return tuple(target)  # type: ignore[return-value]
    return lane


def route_progress(net: RoadNetwork, route: tuple[LaneIndex, ...], lane_index: LaneIndex,
                   position: np.ndarray) -> float:
    """[m] along a route: the lanes before the current one, then the position on it (clipped)."""
    done = 0.0
    for idx in route:
        lane = net.get_lane(idx)
        if idx[:2] == lane_index[:2]:
            return done + float(np.clip(lane.local_coordinates(position)[0], 0, lane.length))
        done += lane.length
    return done if lane_index[:2] == route[-1][:2] else 0.0


def route_length(net: RoadNetwork, route: tuple[LaneIndex, ...]) -> float:
    """[m] the total length of a route."""
    return float(sum(net.get_lane(idx).length for idx in route))


# ---- the road and the env -----------------------------------------------------------------------
@dataclass(frozen=True)
class Contact:
    """Two road users whose footprints were predicted to touch within a frame."""

    time: float  # [s]
    a: RoadObject = field(compare=False)
    b: RoadObject = field(compare=False)


class SimRoad(Road):
    """A plain Road (no built-in yielding: right-of-way comes from duties) that keeps its clock
    and logs each pair's first contact: highway-env records no collision partner."""

    def __init__(self, network: RoadNetwork, np_random: np.random.RandomState) -> None:
        super().__init__(network, [], [], np_random, False, True)
        self.clock = 0.0  # [s]
        self.contacts: list[Contact] = []
        self._pairs: set[tuple[int, int]] = set()
        self.watch: list[tuple[RoadObject, RoadObject]] = []  # pairs whose gap is tracked
        self.min_gap: list[float] = []  # [m] per watched pair, over all frames

    def step(self, dt: float) -> None:
        for vehicle in self.vehicles:
            vehicle.step(dt)
            if isinstance(vehicle, RoutedVehicle):
                vehicle.track_line(self.clock + dt)
        for i, (a, b) in enumerate(self.watch):
            gap = polygon_gap(np.asarray(a.polygon()[:4]), np.asarray(b.polygon()[:4]))
            self.min_gap[i] = min(self.min_gap[i], gap)
        for i, vehicle in enumerate(self.vehicles):
            for other in [*self.vehicles[i + 1:], *self.objects]:
                self._log(vehicle, other, dt)
                vehicle.handle_collisions(other, dt)
        self.clock += dt

    def _log(self, a: RoadObject, b: RoadObject, dt: float) -> None:
        if not (a.collidable and b.collidable and a.solid and b.solid):
            return
        key = (id(a), id(b))
        if key in self._pairs or not a._is_colliding(b, dt)[1]:
            return
        self._pairs.add(key)
        self.contacts.append(Contact(round(self.clock + dt, 6), a, b))


class _NoObservation(ObservationType):
    """The replay perceives through sim.perception: skip highway-env's per-step observation."""

    def space(self) -> spaces.Space:
        return spaces.Box(0.0, 0.0, (1,), dtype=np.float32)

    def observe(self) -> np.ndarray:
        return np.zeros(1, dtype=np.float32)


class SceneEnv(AbstractEnv):
    """A highway-env env over one Scenario (config key "scenario"), stepped 0.5 s at a time."""

    @classmethod
    def default_config(cls) -> dict:
        config = super().default_config()
        config.update({"simulation_frequency": SIM_HZ, "policy_frequency": int(1 / ROUND_S),
                       "screen_width": 640, "screen_height": 640, "scaling": 4.0,
                       "centering_position": [0.5, 0.5], "scenario": None, "seed": 0,
                       "neighbour_vehicles_connected_lanes": True})
        return config

    def define_spaces(self) -> None:
        super().define_spaces()
        self.observation_type = _NoObservation(self)
        self.observation_space = self.observation_type.space()

    def _reset(self) -> None:
        scenario: Scenario = self.config["scenario"]
        rng = np.random.default_rng(self.config["seed"])
        self.road = SimRoad(build_network(scenario.layout), self.np_random)
        self.actors: dict[str, RoadObject] = {}
        for actor in scenario.actors:
            self.actors[actor.name] = _place(self.road, scenario.layout, actor, rng)
        for block in scenario.blocks:
            self.road.objects.append(Building(self.road, block))
        self.controlled_vehicles = [v for a, v in zip(scenario.actors, self.actors.values())
                                    if a.controlled]

    def _reward(self, action: Any) -> float:
        return 0.0

    def _is_terminated(self) -> bool:
        return False

    def _is_truncated(self) -> bool:
        return bool(self.time >= self.config["scenario"].duration)

    def _info(self, obs: Any, action: Any = None) -> dict:
        return {}


def _place(road: SimRoad, layout: Layout, actor: Actor, rng: np.random.Generator) -> RoadObject:
    noise = float(rng.uniform(-actor.jitter, actor.jitter)) if actor.jitter else 0.0
    if actor.kind == "pedestrian":
        ped = Pedestrian(road, actor.start, actor.heading, max(actor.walk_after + noise, 0.0),
                         actor.walk_speed, actor.walk_distance)
        road.vehicles.append(ped)
        return ped
    if actor.kind == "parked_truck":
        truck = ParkedTruck(road, actor.start, actor.heading)
        road.objects.append(truck)
        return truck
    if actor.kind == "stalled_car":
        car = StalledCar(road, actor.start, actor.heading, 0.0)
        road.vehicles.append(car)
        return car
    route = route_for(layout, actor.arm, actor.lane, actor.turn)
    first, s = route_start(road.network, route, actor.s0 + noise)
    lane: AbstractLane = road.network.get_lane(route[first])
    pos, heading = lane.position(s, 0), lane.heading_at(s)
    rest = list(route[first:])  # highway-env consumes the route; `planned` keeps all of it
    vehicle: Vehicle
    if actor.controlled:
        cls = ConnectedTruck if actor.kind == "truck" else RoutedVehicle
        vehicle = cls(road, pos, heading, actor.speed, rest, actor.cruise, route)
        if actor.arm in layout.stop_signs and actor.s0 < layout.stop_s(actor.arm):
            vehicle.sign_s = layout.stop_s(actor.arm)
    else:
        bg = Truck if actor.kind == "truck" else BackgroundCar
        vehicle = bg(road, pos, heading, actor.speed, target_speed=actor.cruise,
                     route=rest, enable_lane_change=False)
        vehicle.planned = route  # type: ignore[attr-defined]
    # at a lane's end or in the box the closest lane can be another connector: pin the lane
    vehicle.lane_index, vehicle.lane = route[first], lane
    if isinstance(vehicle, ControlledVehicle):
        vehicle.target_lane_index = route[first]
    road.vehicles.append(vehicle)
    return vehicle


def route_start(net: RoadNetwork, route: tuple[LaneIndex, ...], s: float) -> tuple[int, float]:
    """The route lane holding route position `s` [m] (its index), and `s` [m] along it."""
    for i, idx in enumerate(route[:-1]):
        length = net.get_lane(idx).length
        if s <= length:
            return i, s
        s -= length
    return len(route) - 1, s


def make_env(scenario: Scenario, seed: int, render: bool = False) -> SceneEnv:
    """A reset env for a scenario and seed (the seed perturbs the actors' `jitter`)."""
    env = SceneEnv(config={"scenario": scenario, "seed": seed},
                   render_mode="rgb_array" if render else None)
    env.reset(seed=seed)
    return env
