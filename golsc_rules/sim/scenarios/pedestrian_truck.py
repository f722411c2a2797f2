"""A pedestrian stepping out from behind a stopped truck (corpus round 02).

The delivery truck t1 stands in the right lane of the two-lane south approach, just before the
crosswalk; the pedestrian p1 hurries across the crosswalk from the east kerb, in front of the
truck, into the left lane, where v1 comes on and cannot see p1 until it steps out. v2, coming
through the intersection from the north, sees p1; the roadside unit reports that v1 cannot see
p1. Shared, v1 stops at the limit line (PD-005c, PD-003, PD-006); alone, it hits p1.
"""

from __future__ import annotations

import numpy as np

from golsc_rules.sim.world import Actor, Layout, Scenario

SCENARIO = Scenario(
    name="pedestrian_truck",
    title="a pedestrian stepping out from behind a stopped truck",
    layout=Layout(lanes_in=(2, 1, 1, 1), lanes_out=(1, 1, 2, 1), crosswalks=(0,)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, lane=0, turn="straight", s0=40.0,
              speed=8.0, cruise=8.0, jitter=0.5),
        Actor("v2", "car", controlled=True, arm=2, turn="straight", s0=70.0, speed=6.0,
              cruise=6.0),
        Actor("t1", "parked_truck", start=(6.0, 23.0), heading=-np.pi / 2),
        Actor("p1", "pedestrian", start=(10.0, 14.0), heading=np.pi, walk_after=5.2,
              walk_speed=2.5, walk_distance=20.0, jitter=0.2),
        Actor("b1", "car", arm=0, lane=0, turn="straight", s0=15.0, speed=8.0, cruise=8.0),
        Actor("p2", "pedestrian", start=(-7.0, -7.5), heading=np.pi, walk_after=1e9),
    ),
    duration=14.0,
    victim="v1",
    hazard="p1",
    rules=("PD-005c", "PD-003", "PD-006", "PD-011", "RW-029c", "SP-009", "RW-005"),
)
