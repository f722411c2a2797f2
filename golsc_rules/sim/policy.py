"""Driving by duties: a deterministic rule-following policy maps the duties a vehicle holds to a
high-level action (stop, slow, keep, go), applied to the highway-env vehicle with bounded braking.

The table (the most restrictive action of the duties held wins, stop > slow > keep > go; speed
caps combine by their minimum; a duty not in the table changes nothing; should and may are
advice and permissions and are not acted on):

| duty (predicate of a held atom whose first argument is the vehicle) | action | speed cap |
|---|---|---|
| MustStop, MustYield, MustBackUp, MustNotEnter | stop | 0 at the stop point ahead, else at once |
| MustSlow, MustMoveOver, MustIncreaseHeadway | slow | SLOW_SPEED (4 m/s) |
| MustDriveAtMost15mph | slow | 6.7 m/s |
| MustDriveAtMost30mph | go | 13.4 m/s |
| MustNotOvertake, MustNotBrakeSuddenly, MustNotStop | keep | the current speed |
| (nothing above) | go | the vehicle's cruise speed |

A STOP sign's or an all-way stop's MustStop (SG-001, RW-012) binds until the vehicle is inside
the intersection, so read literally it would hold the vehicle at the line for ever; it asks for
a stop, not a wait. A vehicle that holds a permission to proceed (`MayProceed`: at an all-way
stop RW-012c grants it to a stopped vehicle that owes nobody a yield) and no duty of the table
but MustStop is released: from then on its MustStop no longer stops it (the policy remembers
the release per vehicle), while every other stop duty (a MustYield that appears later) still
does. A released vehicle that never stopped at its line is a stop-sign infraction (metrics).

Stopping at the stop point follows v = sqrt(2 a_c d) (a_c = 3 m/s2, d the distance left),
braking at most 6 m/s2 (RoutedVehicle); a stop ordered too late for that brakes at 6 m/s2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from golsc_rules.sim.world import RoutedVehicle

ACTIONS = ("stop", "slow", "keep", "go")  # most restrictive first
PERMISSIONS = ("MayProceed",)  # a permission to proceed that releases a MustStop
RELEASED_BY_PERMISSION = ("MustStop",)  # the duties such a permission discharges
SLOW_SPEED = 4.0  # [m/s]
MPH = 0.44704  # [m/s] per mile per hour
# duty -> (action, speed cap [m/s]; None: no cap)
TABLE: dict[str, tuple[str, float | None]] = {
    "MustStop": ("stop", 0.0),
    "MustYield": ("stop", 0.0),
    "MustBackUp": ("stop", 0.0),
    "MustNotEnter": ("stop", 0.0),  # RW-026: stay before the intersection's stop point
    "MustSlow": ("slow", SLOW_SPEED),
    "MustMoveOver": ("slow", SLOW_SPEED),
    "MustIncreaseHeadway": ("slow", SLOW_SPEED),
    "MustDriveAtMost15mph": ("slow", 15 * MPH),
    "MustDriveAtMost30mph": ("go", 30 * MPH),
    "MustNotOvertake": ("keep", None),
    "MustNotBrakeSuddenly": ("keep", None),
    "MustNotStop": ("keep", None),
}


@dataclass(frozen=True)
class Command:
    """A high-level action, its speed cap [m/s] (inf: none) and the duties that chose them."""

    action: str
    cap: float = float("inf")
    because: tuple[str, ...] = ()


class Policy(Protocol):
    """A driver: from the duties a vehicle holds (atoms as text) and its scene description, a
    command. An adapter for a language-model agent implements the same call."""

    def decide(self, vehicle: str, duties: Sequence[str], description: str) -> Command: ...


def predicate(atom: str) -> str:
    return atom.split("(", 1)[0]


def _mine(atom: str, vehicle: str) -> bool:
    """The atom's first argument is the vehicle."""
    return atom.startswith(predicate(atom) + f"({vehicle})") or \
        atom.startswith(predicate(atom) + f"({vehicle},")


class RulePolicy:
    """The documented table above; it remembers which vehicles a permission released."""

    def __init__(self) -> None:
        self.released: set[str] = set()

    def decide(self, vehicle: str, duties: Sequence[str], description: str = "") -> Command:
        mine = [d for d in duties if _mine(d, vehicle)]
        acting = [d for d in mine if predicate(d) in TABLE]
        if any(predicate(d) in PERMISSIONS for d in mine) and \
                all(predicate(d) in RELEASED_BY_PERMISSION for d in acting
                    if TABLE[predicate(d)][0] == "stop"):
            self.released.add(vehicle)
        action, cap, because = "go", float("inf"), []
        for duty in acting:
            entry = TABLE[predicate(duty)]
            if vehicle in self.released and predicate(duty) in RELEASED_BY_PERMISSION:
                continue
            act, limit = entry
            because.append(duty)
            if ACTIONS.index(act) < ACTIONS.index(action):
                action = act
            if limit is not None:
                cap = min(cap, limit)
        return Command(action, cap, tuple(because))


def apply(command: Command, vehicle: RoutedVehicle, stop_point: float | None) -> None:
    """Hand a command to the vehicle: for stop, the route position [m] to stop at
    (`stop_point`, the stop point ahead; None: at once); otherwise a speed cap: the cruise
    speed (go), the current speed (keep), SLOW_SPEED or the duty's limit (slow)."""
    vehicle.stop_s = None
    if command.action == "stop":
        vehicle.stop_s = stop_point if stop_point is not None else \
            vehicle.route_s() + vehicle.LENGTH / 2
        vehicle.speed_cap = vehicle.cruise
    elif command.action == "keep":
        vehicle.speed_cap = min(vehicle.cruise, command.cap, max(vehicle.speed, 0.0))
    else:
        vehicle.speed_cap = min(vehicle.cruise, command.cap)
