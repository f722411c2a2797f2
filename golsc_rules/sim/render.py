"""Pictures of a scenario with highway-env's own renderer (pygame-ce, offscreen), the camera
fixed on the intersection; docs/scenarios/render.py writes the docs' pictures with it.
"""

from __future__ import annotations

import os

import numpy as np

from golsc_rules.comm.round import run_round
from golsc_rules.sim.policy import RulePolicy
from golsc_rules.sim.replay import default_context, drive, observe
from golsc_rules.sim.world import ROUND_S, Scenario, make_env

PICTURE_SIZE = 640  # [px] square
PICTURE_SCALING = 5.0  # [px/m]: the box (24 m) and about 40 m of every arm


def picture(scenario: Scenario, at: float, strategy: str = "none", budget: int = 25,
            seed: int = 0) -> np.ndarray:
    """An RGB frame (H, W, 3) of a replay (the loop of sim.replay) `at` [s]."""
    if os.environ.get("SDL_VIDEODRIVER") == "dummy":
        # highway-env disables its viewer under the dummy driver: every frame would be black
        os.environ["SDL_VIDEODRIVER"] = "offscreen"
    env = make_env(scenario, seed, render=True)
    env.config.update({"screen_width": PICTURE_SIZE, "screen_height": PICTURE_SIZE,
                       "scaling": PICTURE_SCALING, "offscreen_rendering": True})
    corpus, ctx = default_context()
    policy = RulePolicy()  # one per run: it remembers which vehicles a permission released
    for i in range(int(round(at / ROUND_S))):
        obs = observe(env, scenario, corpus)
        report = run_round(ctx, obs.round, strategy, budget, seed * 1000 + i)
        drive(env, scenario, report, policy, obs.descriptions)
        env.step(None)
    env.render()  # creates the viewer; the camera follows controlled_vehicles[0] ...
    assert env.viewer is not None
    env.viewer.window_position = lambda: np.zeros(2)  # type: ignore[method-assign]
    frame = env.render()  # ... so fix it on the intersection and draw again
    env.close()
    assert frame is not None
    return np.asarray(frame)
