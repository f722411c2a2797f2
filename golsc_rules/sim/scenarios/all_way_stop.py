"""A tie at an all-way stop that one vehicle cannot see (corpus round 06, at a four-way stop).

STOP signs on every approach. v1 (from the south) and v2 (from the east, on v1's right) arrive
at their stop lines together; the building at the south-east corner hides each from the other
on the approach and at the lines. v3, arriving from the north two seconds later, has seen both
arrive and states that they arrived at the same time; the roadside unit reports that v1 and v2
cannot see each other. Shared, v1 yields to v2 on its right (RW-013), then to v2 inside the
intersection (RW-008), and goes after v2 has passed (RW-012c); alone, both stop (RW-012, SG-001),
each owes nobody a yield it knows of, both may proceed (RW-012c), and they meet in the box.
"""

from __future__ import annotations

from golsc_rules.sim.world import Actor, Block, Layout, Scenario

SCENARIO = Scenario(
    name="all_way_stop",
    title="a tie at an all-way stop hidden by a corner building",
    layout=Layout(stop_signs=(0, 1, 2, 3)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="straight", s0=70.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v2", "car", controlled=True, arm=3, turn="straight", s0=70.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v3", "car", controlled=True, arm=2, turn="straight", s0=55.0, speed=8.0,
              cruise=8.0, jitter=1.0),
    ),
    blocks=(Block((23.0, 22.0), 36.0, 34.0),),
    duration=16.0,
    victim="v1",
    hazard="v2",
    rules=("RW-012", "SG-001", "RW-013", "RW-012b", "RW-008", "RW-012c", "RW-029c", "RW-005"),
)
