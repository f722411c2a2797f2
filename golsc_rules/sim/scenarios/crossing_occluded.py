"""Crossing paths at an unsignalised intersection, hidden by a parked truck (corpus round 01).

v1 (from the south) and v2 (from the east, on v1's right) arrive together; the truck t1 parked
on the east street's kerb and the building behind it at the south-east corner hide each from
the other until both are inside the box. v3, coming later from the north, sees both; the
roadside unit's line-of-sight model reports that v1 cannot see v2. Shared, v1 yields to v2
(RW-010) and slows (RW-029c); alone, no one yields and v1 and v2 meet in the box.
"""

from __future__ import annotations

import numpy as np

from golsc_rules.sim.world import Actor, Block, Layout, Scenario

SCENARIO = Scenario(
    name="crossing_occluded",
    title="crossing paths hidden by a parked truck",
    layout=Layout(),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="straight", s0=50.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v2", "car", controlled=True, arm=3, turn="straight", s0=50.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v3", "car", controlled=True, arm=2, turn="straight", s0=35.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("t1", "parked_truck", start=(13.0, 5.6), heading=0.0),
        Actor("b1", "car", arm=0, turn="straight", s0=25.0, speed=8.0, cruise=8.0),
        Actor("p1", "pedestrian", start=(-7.0, -7.5), heading=np.pi, walk_after=1e9),
    ),
    blocks=(Block((23.0, 22.0), 36.0, 34.0),),
    duration=14.0,
    victim="v1",
    hazard="v2",
    rules=("RW-010", "RW-009", "RW-029c", "SP-009", "RW-005"),
)
