"""Regenerate the scenario pictures of docs/replay.md: `python docs/scenarios/render.py [NAME...]`
(every scenario, or only those named).

Each picture shows a replay without communication (strategy `none`, seed 0) a moment before
its hazard is revealed, drawn by highway-env's renderer offscreen (golsc_rules.sim.render).
"""

from __future__ import annotations

import sys
from pathlib import Path

from PIL import Image

from golsc_rules.sim.render import picture
from golsc_rules.sim.scenarios import SCENARIOS

HERE = Path(__file__).parent
AT = {"crossing_occluded": 4.0, "pedestrian_truck": 4.5, "left_turn_truck": 5.5,
      "stopped_hidden": 4.5, "all_way_stop": 6.5, "unprotected_left": 6.0,
      "all_way_deadlock": 7.5, "junction_a": 5.5, "junction_b": 6.5}  # [s] before each hazard
DEFAULT_AT = 4.0  # [s]


def main(names: list[str]) -> None:
    for name, scenario in SCENARIOS.items():
        if names and name not in names:
            continue
        frame = picture(scenario, AT.get(name, DEFAULT_AT))
        Image.fromarray(frame).save(HERE / f"{name}.png", optimize=True)


if __name__ == "__main__":
    main(sys.argv[1:])
