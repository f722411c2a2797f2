"""Pictures and animations of a scenario with highway-env's own renderer (pygame-ce, offscreen),
the camera fixed on the intersection; docs/scenarios/render.py writes the docs' pictures with
it, `replay --gif` the animations (`Film`, one frame per 0.5 s round, GIF bytes by Pillow).
"""

from __future__ import annotations

import io
import os

import numpy as np

from golsc_rules.comm.round import run_round
from golsc_rules.sim.policy import RulePolicy
from golsc_rules.sim.replay import default_context, drive, observe
from golsc_rules.sim.world import ROUND_S, Scenario, SceneEnv, make_env

PICTURE_SIZE = 640  # [px] square
PICTURE_SCALING = 5.0  # [px/m]: the box (24 m) and about 40 m of every arm
GIF_SIZE = 320  # [px] square: the picture's view at half the resolution
GIF_SCALING = PICTURE_SCALING * GIF_SIZE / PICTURE_SIZE  # [px/m]
GIF_FRAME_MS = int(ROUND_S * 1000)  # [ms] per frame: one frame per round, played in real time


def picture(scenario: Scenario, at: float, strategy: str = "none", budget: int = 25,
            seed: int = 0) -> np.ndarray:
    """An RGB frame (H, W, 3) of a replay (the loop of sim.replay) `at` [s]."""
    _offscreen()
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


def _offscreen() -> None:
    if os.environ.get("SDL_VIDEODRIVER") == "dummy":
        # highway-env disables its viewer under the dummy driver: every frame would be black
        os.environ["SDL_VIDEODRIVER"] = "offscreen"


class Film:
    """The frames of one replay: pass it as `replay(..., frames=film)`, then `gif()`."""

    def __init__(self) -> None:
        _offscreen()
        self.frames: list[np.ndarray] = []

    def __call__(self, env: SceneEnv) -> None:
        """Grab the env's frame now (the first call sets up the viewer, camera fixed)."""
        if env.viewer is None:
            env.config.update({"screen_width": GIF_SIZE, "screen_height": GIF_SIZE,
                               "scaling": GIF_SCALING, "offscreen_rendering": True})
            env.render()
            assert env.viewer is not None
            env.viewer.window_position = lambda: np.zeros(2)  # type: ignore[method-assign]
            # render() turns on highway-env's intermediate frames inside step(): not wanted
            env._automatic_rendering = lambda: None  # type: ignore[method-assign]
        frame = env.render()
        assert frame is not None
        self.frames.append(np.asarray(frame))

    def gif(self) -> bytes:
        """The frames as an animated GIF, looping, at GIF_FRAME_MS per frame (same frames,
        same bytes)."""
        from PIL import Image

        images = [Image.fromarray(f) for f in self.frames]
        if not images:
            raise ValueError("no frames to animate")
        buffer = io.BytesIO()
        images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:],
                       duration=GIF_FRAME_MS, loop=0, optimize=False)
        return buffer.getvalue()
