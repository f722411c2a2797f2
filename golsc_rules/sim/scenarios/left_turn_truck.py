"""A left turn across an oncoming vehicle hidden behind a turning truck (corpus round 03).

v1 comes from the south and turns left. The truck t1, oncoming from the north, pulls into the
box to turn left too and stops there, still nearly in line with its lane, for the pedestrian p1
on the east crosswalk (RW-018, PD-005); its body hides the north approach's right lane, where
v2 comes on straight at the limit, until about 1 s before v2 reaches v1's path: too late for v1
to stop at 6 m/s2. t1 sees both; the roadside unit reports that v1 and v2 cannot see each other.
Shared, v1 yields to the oncoming hazard (RW-017) and slows (RW-029c); alone, v1 turns across
v2's path.
"""

from __future__ import annotations

import numpy as np

from golsc_rules.sim.world import Actor, Layout, Scenario

SCENARIO = Scenario(
    name="left_turn_truck",
    title="a left turn across an oncoming vehicle hidden behind a turning truck",
    layout=Layout(lanes_in=(1, 1, 2, 1), lanes_out=(2, 1, 1, 1), crosswalks=(3,)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="left", s0=55.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("t1", "truck", controlled=True, arm=2, lane=0, turn="left", s0=100.0,
              speed=5.0, cruise=5.0),
        Actor("v2", "car", controlled=True, arm=2, lane=1, turn="straight", s0=33.0,
              speed=10.0, cruise=10.0, jitter=1.0),
        Actor("p1", "pedestrian", start=(14.0, -1.8), heading=np.pi / 2, walk_speed=0.6,
              walk_distance=9.0),
    ),
    duration=14.0,
    victim="v1",
    hazard="v2",
    rules=("RW-017", "RW-029c", "RW-018", "PD-005", "RW-005", "TN-001", "TN-010",
           "FD-019"),
)
