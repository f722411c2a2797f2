"""Scene descriptions: from the ground truth it perceives, each vehicle (and the roadside unit)
writes its view in the corpus's structured English; its facts are what the English front end
parses back from that text (the captioner and the logic encoder), so words and facts agree.

Thresholds are the vocabulary's (`threshold` lines): Stopped < 0.1 m/s, Hazard: time to conflict
< 4 s, Nearby < 30 m, ArrivedSameTime: arrival times within 1 s (at STOP lines the remembered
arrivals, world.RoutedVehicle.track_line). NoRoomToClear: a stopped vehicle in the exit lane
within the vehicle's length + 2 m beyond the box.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from golsc_rules.errors import GolscError
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.facts import GroundLiteral, from_english
from golsc_rules.ir.vocabulary import Vocabulary, article
from golsc_rules.sim.perception import Sight, line_clear
from golsc_rules.sim.truth import PATH_STEP, WALK_STEP, Body, Truth
from golsc_rules.sim.world import ARM, BOX, LANE_WIDTH, SPEED_LIMIT, rot
from golsc_rules.syntax.english import parse_english_facts
from golsc_rules.syntax.source import Source

INTERSECTION = "i1"  # the scene name of the intersection
STOPPED = 0.1  # [m/s] vocabulary: Stopped
HAZARD_TTC = 4.0  # [s] vocabulary: Hazard
NEARBY = 30.0  # [m] vocabulary: Nearby (100 ft)
SAME_TIME = 1.0  # [s] vocabulary: ArrivedSameTime
ARRIVAL_RANGE = 40.0  # [m] arrival order is judged within this distance of the stop points
CLEARANCE = 2.6  # [m] two paths closer than this conflict (a lane's width less a margin)
FOLLOW_RANGE = 30.0  # [m] Following: directly behind within this distance
BLIND_RANGE = 30.0  # [m] vocabulary: the last 100 ft before the crossing
CROSS_VIEW = 30.0  # [m] vocabulary: view along each cross street < 100 ft
OVER_LIMIT = 0.5  # [m/s] tolerance over the posted limit
ROOM_MARGIN = 2.0  # [m] NoRoomToClear: room beyond the box a vehicle needs, over its length
# Facts every vehicle states about itself that no scenario changes (views hold many facts that
# do not matter to the hazard, as the corpus's hand-written rounds do).
CONSTANT_NEGATIVES = ("EmergencyMode", "Backing", "Hydroplaning", "LowVisibility",
                      "SlipperyRoad", "MakingUTurn", "CrossingSidewalk")

Fact = tuple[str, tuple[str, ...], bool]  # predicate, arguments, negated
# What anyone who sees an approaching vehicle states about its approach's control (Layout.control)
CONTROL_FACTS: dict[str, Callable[[str], list[Fact]]] = {
    "uncontrolled": lambda n: [("AtUncontrolledIntersection", (n,), False)],
    "all_way": lambda n: [("AtAllWayStop", (n,), False), ("FacesStopSign", (n,), False)],
    "stop": lambda n: [("FacesStopSign", (n,), False)],
    "through": lambda n: [("OnThroughRoad", (n,), False)],
    "yield": lambda n: [("FacesYieldSign", (n,), False)],
    "terminating": lambda n: [("AtUncontrolledIntersection", (n,), False),
                              ("OnTerminatingRoad", (n,), False)],
    "major": lambda n: [("AtUncontrolledIntersection", (n,), False),
                        ("OnThroughRoad", (n,), False)],
}


@dataclass(frozen=True)
class Description:
    """One source's scene description: its English text and the literals parsed from it."""

    owner: str
    text: str
    facts: tuple[GroundLiteral, ...]  # without sort facts
    sorts: tuple[tuple[str, str], ...]  # entity -> sort, from the text's sort sentences


# ---- English -----------------------------------------------------------------------------------
def sentence(vocab: Vocabulary, fact: Fact) -> str:
    """One fact as an English sentence through its predicate's template."""
    pred, args, negated = fact
    text = vocab.predicates[pred].template.render(args, None)
    return ("It is not the case that " + text if negated else text[:1].upper() + text[1:]) + "."


def sort_sentence(vocab: Vocabulary, name: str, sort: str) -> str:
    noun = vocab.sorts[sort].noun
    return f"{name[:1].upper() + name[1:]} is {article(noun)} {noun}."


def write(vocab: Vocabulary, sorts: dict[str, str], facts: Sequence[Fact]) -> str:
    """The description: a sort sentence for each entity the facts name, then the facts."""
    named = dict.fromkeys(a for _, args, _ in facts for a in args)
    lines = [sort_sentence(vocab, n, sorts[n]) for n in named]
    return " ".join(lines + [sentence(vocab, f) for f in dict.fromkeys(facts)])


def read(corpus: Corpus, owner: str, text: str) -> Description:
    """Parse a description with the English front end; a mistake is a GolscError."""
    vocab = corpus.vocabulary
    if corpus.english is None:
        raise GolscError([])
    nodes = parse_english_facts(corpus.english, vocab, Source.of(f"<{owner}>", text))
    lits, diags = from_english(nodes, vocab)
    if diags:
        raise GolscError(diags)
    sorts: dict[str, str] = {}
    facts = []
    for lit in lits:
        sort = vocab.predicates[lit.atom.pred].sort_of  # the sort a sort predicate declares
        if sort is not None:
            sorts.setdefault(lit.atom.args[0], sort)
        else:
            facts.append(lit)
    return Description(owner, text, tuple(dict.fromkeys(facts)), tuple(sorts.items()))


# ---- geometry of relations ---------------------------------------------------------------------
def _pts(b: Body) -> np.ndarray:
    return np.asarray(b.path, dtype=float).reshape(-1, 2)


def conflict(a: Body, b: Body) -> tuple[int, int] | None:
    """Indices of the first points of a's and b's paths closer than CLEARANCE, if any."""
    pa, pb = _pts(a), _pts(b)
    if len(pa) == 0 or len(pb) == 0:
        return None
    d = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)
    near = np.argwhere(d < CLEARANCE + (a.width + b.width) / 4)
    if len(near) == 0:
        return None
    i, j = near[np.argmin(near[:, 0] + near[:, 1])]
    return int(i), int(j)


def same_lane(a: Body, b: Body) -> bool:
    return a.lane is not None and b.lane is not None and a.lane == b.lane


def ahead(a: Body, b: Body) -> float:
    """[m] how far b is ahead of a along a's heading."""
    d = b.xy - a.xy
    return float(d @ np.array([np.cos(a.heading), np.sin(a.heading)]))


def paths_cross(a: Body, b: Body) -> bool:
    """The routes conflict in the shared area: not one following the other in a lane."""
    if same_lane(a, b) or not (a.stage in ("approaching", "inside") or not a.is_vehicle):
        return False
    if a.is_vehicle and b.is_vehicle and b.stage not in ("approaching", "inside"):
        return False
    return conflict(a, b) is not None


def hazard(b: Body, a: Body) -> bool:
    """b is a hazard to a: b would reach the conflict of their paths within HAZARD_TTC."""
    if b.speed <= STOPPED or same_lane(a, b):
        return False
    c = conflict(a, b)
    if c is None:
        return False
    step = PATH_STEP if b.is_vehicle else WALK_STEP  # [m] between path points
    return c[1] * step / b.speed < HAZARD_TTC


def in_path_of(b: Body, a: Body) -> bool:
    """b stands on a's path ahead (or, walking, will step onto it within its walking path)."""
    if not a.is_vehicle or a.stage not in ("approaching", "inside") or same_lane(a, b):
        return False
    pa = _pts(a)[1:]
    pb = _pts(b) if not b.is_vehicle else np.asarray([b.position], dtype=float)
    if len(pa) == 0 or len(pb) == 0:
        return False
    d = np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)
    return bool(d.min() < (a.width + b.width) / 2 + 0.5) and ahead(a, b) > 0


def blocks_exit(b: Body, a: Body) -> bool:
    """b stands in a's exit lane so close beyond the box that a, entering now, would be left
    stopped inside it (the vocabulary's NoRoomToClear): b stopped, its rear within a's length
    plus ROOM_MARGIN of the exit, and a at the intersection (within ARRIVAL_RANGE)."""
    if a.exit_start is None or a.stage != "approaching" or b.speed >= STOPPED or \
            not b.is_vehicle or a.stop_s - a.route_s > ARRIVAL_RANGE:
        return False
    u = np.array([np.cos(a.exit_heading), np.sin(a.exit_heading)])
    d = b.xy - np.asarray(a.exit_start)
    lon, lat = float(d @ u), float(u[0] * d[1] - u[1] * d[0])
    return abs(lat) < LANE_WIDTH / 2 and -b.length / 2 <= lon - b.length / 2 <= \
        a.length + ROOM_MARGIN


def arrival(a: Body, b: Body) -> str:
    """'same', 'before' (b before a), 'after' or '' for two vehicles near the intersection."""
    if b.stage == "inside" and a.stage == "approaching":
        return "before"
    if a.stage != "approaching" or b.stage != "approaching":
        return ""
    if a.stop_s - a.route_s > ARRIVAL_RANGE or b.stop_s - b.route_s > ARRIVAL_RANGE:
        return ""
    ea, eb = a.eta(), b.eta()
    if a.arrival is not None and b.arrival is not None:  # STOP lines: remembered arrivals
        ea, eb = a.arrival, b.arrival
    if abs(ea - eb) < SAME_TIME or (np.isinf(ea) and np.isinf(eb)):
        return "same"
    return "before" if eb < ea else "after"


# ---- the facts ---------------------------------------------------------------------------------
def entity_facts(b: Body) -> list[Fact]:
    """What anyone who sees b states about b alone."""
    out: list[Fact] = [("Stopped", (b.name,), b.speed >= STOPPED)]
    if not b.is_vehicle:
        out.append(("InCrosswalk", (b.name,), not b.in_crosswalk))
        if not b.walking and not b.in_crosswalk:
            out.append(("WaitingAtCurb", (b.name,), False))
        return out
    if b.stage == "approaching":
        out += [("Approaching", (b.name, INTERSECTION), False),
                ("InsideIntersection", (b.name,), True)]
        out += CONTROL_FACTS[b.control](b.name)
    elif b.stage == "inside":
        out += [("InsideIntersection", (b.name,), False), ("In", (b.name, INTERSECTION), False)]
    if b.stage in ("approaching", "inside") and b.turn:
        turn = {"straight": "GoingStraight", "left": "TurningLeft", "right": "TurningRight"}
        out.append((turn[b.turn], (b.name,), False))
    return out


def pair_facts(a: Body, b: Body) -> list[Fact]:
    """What anyone who sees both states about b relative to a."""
    out: list[Fact] = []
    x, y = b.name, a.name
    if float(np.linalg.norm(a.xy - b.xy)) < NEARBY:
        out.append(("Nearby", (x, y), False))
    if a.is_vehicle and b.is_vehicle and a.stage in ("approaching", "inside") \
            and b.stage in ("approaching", "inside") and a.arm != b.arm:
        rel = (b.arm - a.arm) % 4
        out.append(("Oncoming", (x, y), False) if rel == 2 else ("CrossTraffic", (x, y), False))
        if rel == 3:
            out.append(("OnRightOf", (x, y), False))
        order = arrival(a, b)
        if order == "same":
            out.append(("ArrivedSameTime", (y, x), False))
        elif order == "before":
            out.append(("ArrivedBefore", (x, y), False))
    if paths_cross(a, b):
        out.append(("PathsCross", (y, x), False))
    if hazard(b, a):
        out.append(("Hazard", (x, y), False))
    if in_path_of(b, a):
        out.append(("InPathOf", (x, y), False))
    if blocks_exit(b, a):
        out.append(("NoRoomToClear", (y,), False))
    if same_lane(a, b) and 0 < ahead(a, b) < FOLLOW_RANGE:
        out += [("Following", (y, x), False), ("SameLane", (y, x), False),
                ("SameLane", (x, y), False)]
    return out


def _check_points(me: Body) -> list[np.ndarray]:
    """The places an approaching vehicle must check: each cross street CROSS_VIEW out from the
    box, on its inbound lane, and the middle of the box."""
    pts = [np.zeros(2)]
    for arm in ((me.arm + 1) % 4, (me.arm + 3) % 4, (me.arm + 2) % 4):
        pts.append(rot(np.array([[LANE_WIDTH / 2, BOX + CROSS_VIEW]]), arm)[0])
    return pts


def self_facts(me: Body, sensor: np.ndarray, seen: Iterable[Body], static: list[np.ndarray],
               polygons: dict[str, np.ndarray], crosswalk: bool, lanes: int) -> list[Fact]:
    """What a vehicle states about itself and its own view."""
    n = me.name
    out: list[Fact] = [(p, (n,), True) for p in CONSTANT_NEGATIVES]
    out.append(("AbovePostedLimit", (n,), me.speed <= SPEED_LIMIT + OVER_LIMIT))
    if lanes > 1:
        out.append(("MultiLaneRoad", (n,), False))
    if me.stage != "approaching":
        return out
    if crosswalk and me.route_s < me.stop_s:
        out += [("LimitLineAhead", (n,), False), ("CrosswalkAhead", (n,), False)]
    checks = _check_points(me)
    if me.stop_s - me.route_s < BLIND_RANGE and not all(line_clear(sensor, p, static)
                                                         for p in checks[1:3]):
        out.append(("ApproachingBlindIntersection", (n,), False))
    for b in seen:
        if b.is_vehicle and any(not line_clear(sensor, p, [polygons[b.name]]) for p in checks):
            out.append(("Occludes", (b.name, n), False))
    return out


def vehicle_facts(truth: Truth, sight: Sight, static: list[np.ndarray],
                  polygons: dict[str, np.ndarray], sensor: np.ndarray, crosswalk: bool,
                  lanes: int) -> list[Fact]:
    """A vehicle's view: itself, everyone it sees, and every pair among them."""
    me = truth.body(sight.observer)
    seen = [truth.body(n) for n in sight.seen]
    group = [me, *seen]
    out = self_facts(me, sensor, seen, static, polygons, crosswalk, lanes)
    out += [("CanSee", (me.name, b.name), False) for b in seen]
    for b in group:
        out += entity_facts(b)
    for a in group:
        for b in group:
            if a is not b:
                out += pair_facts(a, b)
    return out


def rsu_facts(truth: Truth, sights: Sequence[Sight], rsu_range: float = ARM) -> list[Fact]:
    """The roadside unit's line-of-sight model: a connected vehicle cannot see a road user in
    its range whose path crosses its own or who stands in its path."""
    out: list[Fact] = []
    for s in sights:
        me = truth.body(s.observer)
        for name in s.hidden:
            b = truth.body(name)
            if float(np.linalg.norm(b.xy)) > rsu_range:
                continue
            if paths_cross(me, b) or in_path_of(b, me):
                out.append(("CanSee", (me.name, name), True))
    return out
