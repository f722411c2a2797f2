"""Three vehicles arriving together at an all-way stop, one tie hidden by a corner building
(corpus round 06, on the four-arm layout).

STOP signs on every approach. v1 (from the south), v2 (from the east, on v1's right) and v3
(from the west, v1 on its right) reach their stop lines at the same time; the building at the
south-east corner hides v1 and v2 from each other, and v3 sees both. The tie rule makes a chain:
v3 yields to v1 and v1 to v2 (RW-013), so v2 goes first, then v1, then v3. Alone, v3 yields to
v1, which it sees (RW-013), while v1 and v2 each owe nobody a yield they know of, may both
proceed (RW-012c) and meet in the box. Shared (v3's view: the tie, v2 on v1's right, their
crossing paths; the roadside unit: v1 and v2 cannot see each other), v1 yields to v2 and slows
(RW-013, RW-029c) and then to v2 inside the box (RW-008).

How it differs from all_way_stop: there, v1 and v2 tie and v3 arrives two seconds later, saw
both arrive, and is itself first only in order (RW-012b); here all three arrive together, every
vehicle is in the tie, and the third one is itself owed a yield by nobody but owes one. A real
deadlock (each of three tied vehicles with the next on its right, round 06's Y junction) cannot
be laid out on four arms at right angles: with three vehicles on arms a, b, c each with the next
on its right, b = a + 3, c = a + 2 and a = a + 1 (mod 4), a contradiction.
"""

from __future__ import annotations

from golsc_rules.sim.world import Actor, Block, Layout, Scenario

SCENARIO = Scenario(
    name="all_way_deadlock",
    title="three vehicles tied at an all-way stop, one tie hidden by a corner building",
    layout=Layout(stop_signs=(0, 1, 2, 3)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="straight", s0=70.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v2", "car", controlled=True, arm=3, turn="straight", s0=70.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("v3", "car", controlled=True, arm=1, turn="straight", s0=70.0, speed=8.0,
              cruise=8.0, jitter=1.0),
        Actor("p1", "pedestrian", start=(-15.0, -15.0), heading=0.0, walk_after=1e9),
    ),
    blocks=(Block((23.0, 22.0), 36.0, 34.0),),
    duration=18.0,
    victim="v1",
    hazard="v2",
    rules=("RW-012", "SG-001", "RW-013", "RW-012c", "RW-008", "RW-029c", "SP-009", "RW-005"),
)
