"""A stopped vehicle hidden behind the vehicle ahead (corpus round 04, at the intersection).

v1 follows the truck t1 closely from the south, going straight. The car s1 has broken down just
beyond the intersection in v1's exit lane; the truck hides it until t1 turns off inside the box,
and by then v1 is inside too, where RW-026 no longer applies and no rule tells it to stop. t1
sees s1 and states that v1 has no room to clear the intersection; shared, v1 must not enter
(RW-026) and stops at the line; alone, it runs into s1.
"""

from __future__ import annotations

import numpy as np

from golsc_rules.sim.world import Actor, Layout, Scenario

SCENARIO = Scenario(
    name="stopped_hidden",
    title="a stopped vehicle hidden behind the vehicle ahead",
    layout=Layout(),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="straight", s0=50.0, speed=8.0,
              cruise=8.0, jitter=0.5),
        Actor("t1", "truck", controlled=True, arm=0, turn="left", s0=62.5, speed=8.0,
              cruise=8.0),
        Actor("s1", "stalled_car", start=(2.0, -17.0), heading=-np.pi / 2),
    ),
    duration=14.0,
    victim="v1",
    hazard="s1",
    rules=("RW-026", "RW-005", "TN-001", "TN-010", "FD-019"),
)
