"""A minor road joining a major road at a T junction, a corner building hiding a major-road
vehicle (corpus round 09, as an uncontrolled T: the corpus's two-way STOP gives no permission to
go on after the stop, so the junction has no sign and RW-011 decides).

The minor road comes from the south; the major road runs west-east and the north arm is
missing. v1, on the minor road, turns left (west); the building at the south-west corner hides
v2, which comes along the major road from the west (v1's left) at the limit, until v2 is at the
box. v3, on the major road from the east, goes straight and sees both; the background car b1
has just crossed. Alone, v1 yields to v3, which it sees (RW-011), and then turns across v2's
lane; shared, v3 states v2's approach and their crossing paths, the roadside unit that v1
cannot see v2, and v1 yields to v2 as well (RW-011) and slows (RW-029c).
"""

from __future__ import annotations

from golsc_rules.sim.world import Actor, Block, Layout, Scenario

SCENARIO = Scenario(
    name="junction_a",
    title="a T junction whose corner building hides a major-road vehicle",
    layout=Layout(arms=(0, 1, 3)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="left", s0=78.0, speed=7.0,
              cruise=7.0, jitter=1.0),
        Actor("v2", "car", controlled=True, arm=1, turn="straight", s0=55.0, speed=10.0,
              cruise=10.0, jitter=1.0),
        Actor("v3", "car", controlled=True, arm=1, turn="straight", s0=85.0, speed=10.0,
              cruise=10.0),
        Actor("b1", "car", arm=3, turn="straight", s0=90.0, speed=9.0, cruise=9.0),
    ),
    blocks=(Block((-23.0, 22.0), 36.0, 34.0),),
    duration=14.0,
    victim="v1",
    hazard="v2",
    rules=("RW-011", "RW-029c", "SP-009", "RW-005", "TN-001", "TN-010", "FD-019", "RW-022b"),
)
