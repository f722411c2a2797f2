"""Run metrics: collisions with the partner's type, route completion from the stored route, stop-
sign and red-light infractions, time outside the route lane, and the CARLA-style driving score.

IP = 0.50^pedestrian collisions * 0.60^vehicle * 0.65^static * 0.70^red lights * 0.80^stop signs
* (1 - the fraction of the run outside the route lane); DS = RC * IP.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from golsc_rules.sim.world import Contact, Scenario, SceneEnv

PENALTY = {"pedestrian": 0.50, "vehicle": 0.60, "static": 0.65, "red_light": 0.70,
           "stop_sign": 0.80}
NEAR_MISS = 0.5  # [m] a gap between footprints below this, without contact, is a near miss


@dataclass(frozen=True)
class Collision:
    vehicle: str
    partner: str
    partner_type: str  # the partner's sort (vehicle, large_vehicle, pedestrian) or "static"
    time: float  # [s]


@dataclass(frozen=True)
class VehicleMetrics:
    name: str
    rc: float  # route completion in [0, 1]
    ip: float  # infraction penalty in [0, 1]
    ds: float  # driving score RC * IP in [0, 1]
    collisions: int
    red_lights: int
    stop_signs: int
    outside_s: float  # [s] outside the route lane


def penalty_type(sort: str) -> str:
    """The CARLA penalty class of a collision partner."""
    if sort == "pedestrian":
        return "pedestrian"
    return "static" if sort == "static" else "vehicle"


def infraction_penalty(collisions: Sequence[str], red_lights: int, stop_signs: int,
                       outside_fraction: float) -> float:
    """IP from the partners' sorts, the signal and sign infractions and the outside fraction."""
    ip = float(np.prod([PENALTY[penalty_type(s)] for s in collisions])) if collisions else 1.0
    ip *= PENALTY["red_light"] ** red_lights * PENALTY["stop_sign"] ** stop_signs
    return ip * (1.0 - min(max(outside_fraction, 0.0), 1.0))


def collisions(env: SceneEnv, scenario: Scenario, contacts: Sequence[Contact]
               ) -> tuple[Collision, ...]:
    """One record per controlled vehicle and contact, with the partner's name and sort."""
    names = {id(obj): name for name, obj in env.actors.items()}
    controlled = {a.name for a in scenario.actors if a.controlled}
    out = []
    for c in contacts:
        a, b = names.get(id(c.a), "building"), names.get(id(c.b), "building")
        for me, other in ((a, b), (b, a)):
            if me in controlled:
                sort = scenario.actor(other).sort if other != "building" else "static"
                out.append(Collision(me, other, sort, c.time))
    return tuple(out)
