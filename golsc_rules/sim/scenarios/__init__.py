"""The replay scenarios, one module each; SCENARIOS maps a module name to its Scenario."""

from __future__ import annotations

from golsc_rules.sim.scenarios import (
    all_way_deadlock,
    all_way_stop,
    crossing_occluded,
    junction_a,
    junction_b,
    left_turn_truck,
    pedestrian_truck,
    stopped_hidden,
    unprotected_left,
)
from golsc_rules.sim.world import Scenario

SCENARIOS: dict[str, Scenario] = {m.SCENARIO.name: m.SCENARIO
                                  for m in (crossing_occluded, pedestrian_truck, left_turn_truck,
                                            stopped_hidden, all_way_stop, unprotected_left,
                                            all_way_deadlock, junction_a, junction_b)}
