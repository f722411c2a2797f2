"""An unprotected left turn with four connected vehicles (corpus round 05, at an uncontrolled
intersection: the simulator has no signals).

v1 comes from the south and turns left (west). The oncoming truck v3 has pulled into the box to
turn left as well and waits there for the pedestrian p1 on the east crosswalk (RW-018, PD-005);
its body hides the north approach's outer lane, where v2 comes on straight at the limit. v4,
from the east, waits at its limit line for p1 (PD-003) and sees v2 along the north approach
past the truck. Alone, v1 owes the turning truck nothing (RW-017's exception for an oncoming
left turn) and turns across v2's path; shared, v4 states v2's approach, its hazard to v1 and
their crossing paths, the roadside unit that v1 cannot see v2, and v1 yields (RW-017) and slows
(RW-029c). The truck's geometry is left_turn_truck's; what differs is the fourth vehicle, the
witness on the cross street (round 05's v4), and the background car b1 queued behind it.
"""

from __future__ import annotations

import numpy as np

from golsc_rules.sim.world import Actor, Layout, Scenario

SCENARIO = Scenario(
    name="unprotected_left",
    title="an unprotected left turn across an oncoming car hidden by a waiting truck",
    layout=Layout(lanes_in=(1, 1, 2, 1), lanes_out=(2, 1, 1, 1), crosswalks=(3,)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="left", s0=55.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v2", "car", controlled=True, arm=2, lane=1, turn="straight", s0=33.0,
              speed=10.0, cruise=10.0, jitter=1.0),
        Actor("v3", "truck", controlled=True, arm=2, lane=0, turn="left", s0=100.0,
              speed=5.0, cruise=5.0),
        Actor("v4", "car", controlled=True, arm=3, turn="straight", s0=75.0, speed=6.0,
              cruise=6.0, jitter=1.0),
        Actor("p1", "pedestrian", start=(14.0, -1.8), heading=np.pi / 2, walk_speed=0.6,
              walk_distance=9.0),
        Actor("b1", "car", arm=3, turn="straight", s0=55.0, speed=6.0, cruise=6.0),
    ),
    duration=14.0,
    victim="v1",
    hazard="v2",
    rules=("RW-017", "RW-029c", "RW-018", "PD-005", "PD-003", "RW-009", "RW-005", "TN-001",
           "TN-010", "FD-019"),
)
