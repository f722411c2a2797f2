"""Perception per vehicle: a sensor range and line-of-sight occlusion by the footprints of vehicles,
pedestrians, parked trucks and buildings (numpy geometry on highway-env's ground truth).

A target is seen when the sight line from the observer's sensor to at least MIN_POINTS of its
sample points (its centre and its four corners, pulled 10% inwards) crosses no other footprint.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np
from highway_env.vehicle.objects import RoadObject

SENSOR_RANGE = 80.0  # [m] camera and radar range of a connected vehicle
SENSOR_SETBACK = 1.0  # [m] the sensor sits this far behind the front bumper
INSET = 0.9  # [] sample corners are pulled towards the centre by this factor
MIN_POINTS = 1  # [] sample points that must be in sight


def footprint(obj: RoadObject) -> np.ndarray:
    """The 4 corners of an object's rectangle, counter-clockwise in the frame's orientation."""
    return np.asarray(obj.polygon()[:4], dtype=float)


def sensor_position(obj: RoadObject) -> np.ndarray:
    """[m] where a vehicle's sensor sits: on its axis, SENSOR_SETBACK behind the front."""
    return np.asarray(obj.position, dtype=float) + obj.direction * (obj.LENGTH / 2
                                                                     - SENSOR_SETBACK)


def sample_points(obj: RoadObject) -> np.ndarray:
    """The centre and the four corners (pulled inwards by INSET) of an object's footprint."""
    centre = np.asarray(obj.position, dtype=float)
    return np.vstack([centre, centre + INSET * (footprint(obj) - centre)])


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Sign of the turn a -> b -> c, broadcast over leading axes."""
    ab, ac = b - a, c - a
    return np.sign(ab[..., 0] * ac[..., 1] - ab[..., 1] * ac[..., 0])


def blocked(origin: np.ndarray, points: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """For each point (N, 2): whether the segment origin -> point crosses or ends inside one of
    the convex polygons (M, 4, 2). Returns a bool array (N,)."""
    if len(polygons) == 0:
        return np.zeros(len(points), dtype=bool)
    p = np.broadcast_to(origin, points.shape)[:, None, None, :]  # (N, 1, 1, 2)
    r = points[:, None, None, :]
    q0 = polygons[None, :, :, :]  # (1, M, 4, 2)
    q1 = np.roll(polygons, -1, axis=1)[None, :, :, :]
    crosses = (_orient(q0, q1, p) * _orient(q0, q1, r) < 0) & \
        (_orient(p, r, q0) * _orient(p, r, q1) < 0)
    side = _orient(q0, q1, r)  # (N, M, 4)
    inside = np.all(side > 0, axis=2) | np.all(side < 0, axis=2)
    return np.asarray(np.any(crosses.any(axis=2) | inside, axis=1))


@dataclass(frozen=True)
class Sight:
    """What one observer perceives: the names in sight, and those in range but hidden."""

    observer: str
    seen: tuple[str, ...]
    hidden: tuple[str, ...]


def sight(observer: str, bodies: Mapping[str, RoadObject], occluders: Iterable[np.ndarray] = (),
          sensor_range: float = SENSOR_RANGE) -> Sight:
    """Who `observer` sees among the named `bodies` (road users, which also occlude each other);
    `occluders` are the footprints of anonymous static occluders (buildings)."""
    me = bodies[observer]
    origin = sensor_position(me)
    polys = {n: footprint(b) for n, b in bodies.items()}
    static = list(occluders)
    seen: list[str] = []
    hidden: list[str] = []
    for name, body in bodies.items():
        if name == observer or np.linalg.norm(body.position - origin) > sensor_range:
            continue
        others = [polys[n] for n in bodies if n not in (name, observer)] + static
        stack = np.asarray(others).reshape(-1, 4, 2)
        clear = ~blocked(origin, sample_points(body), stack)
        (seen if int(clear.sum()) >= MIN_POINTS else hidden).append(name)
    return Sight(observer, tuple(seen), tuple(hidden))


def line_clear(origin: np.ndarray, point: np.ndarray, polygons: Iterable[np.ndarray]) -> bool:
    """Whether the sight line origin -> point crosses none of the polygons."""
    stack = np.asarray(list(polygons)).reshape(-1, 4, 2)
    return not bool(blocked(origin, np.asarray([point], dtype=float), stack)[0])


def polygon_gap(p: np.ndarray, q: np.ndarray) -> float:
    """[m] the distance between two convex polygons (4, 2) that do not overlap (0 if they do)."""
    def point_seg(pts: np.ndarray, poly: np.ndarray) -> float:
        a, b = poly, np.roll(poly, -1, axis=0)
        ab = b - a
        t = np.clip(np.einsum("mk,nmk->nm", ab, pts[:, None, :] - a[None]) /
                    np.maximum(np.einsum("mk,mk->m", ab, ab), 1e-12), 0, 1)
        proj = a[None] + t[..., None] * ab[None]
        return float(np.min(np.linalg.norm(pts[:, None, :] - proj, axis=2)))
    return min(point_seg(p, q), point_seg(q, p))
