"""A minor road joining a two-lane major road at a YIELD sign, a stopped bus hiding a vehicle
in the far lane (corpus round 10, without the cyclist: the simulator has no cyclists).

A T junction: the minor road comes from the south with a YIELD sign; the major road runs
west-east with two lanes each way, and the north arm is missing. The bus t1 stands at its stop
in the kerb lane of the eastbound approach, just before the junction, the car b1 queued behind
it; u1, a car without a radio (not connected, driven by IDM: it brakes only for what is in its
lane), comes on in the inner eastbound lane beside the bus, hidden from v1, which turns left
(west) across both eastbound lanes. v2, from the east, turns left into the minor road first
(v1 yields to it, RW-023b, and sees it go); v3, westbound in the outer lane, sees u1 past the
bus and v1. Alone, v1 slows at its sign (RW-023), yields to v2 and then, seeing no one else it
must yield to, turns across u1's lane; shared, v3 states u1's approach, its hazard to v1 and
their crossing paths, the roadside unit that v1 cannot see u1, and v1 yields to u1 as well
(RW-023b, SG-002c) and slows (RW-029c).
"""

from __future__ import annotations

from golsc_rules.sim.world import Actor, Layout, Scenario

SCENARIO = Scenario(
    name="junction_b",
    title="a YIELD-sign junction whose stopped bus hides a vehicle in the far lane",
    layout=Layout(lanes_in=(1, 2, 1, 2), lanes_out=(1, 2, 1, 2), yield_signs=(0,),
                  arms=(0, 1, 3)),
    actors=(
        Actor("v1", "car", controlled=True, arm=0, turn="left", s0=88.0, speed=4.0,
              cruise=8.0, jitter=1.0),
        Actor("v2", "car", controlled=True, arm=3, lane=0, turn="left", s0=80.0,
              speed=8.0, cruise=8.0, jitter=1.0),
        Actor("v3", "car", controlled=True, arm=3, lane=1, turn="straight", s0=60.0,
              speed=9.0, cruise=9.0, jitter=1.0),
        Actor("t1", "parked_truck", start=(-19.0, 6.0), heading=0.0),
        Actor("u1", "car", arm=1, lane=0, turn="straight", s0=24.0, speed=10.0, cruise=10.0,
              jitter=1.0),
        Actor("b1", "car", arm=1, lane=1, turn="straight", s0=50.0, speed=6.0, cruise=6.0),
    ),
    duration=14.0,
    victim="v1",
    hazard="u1",
    rules=("RW-023", "RW-023b", "SG-002c", "RW-029c", "RW-005", "TN-001", "TN-010", "FD-019"),
)
