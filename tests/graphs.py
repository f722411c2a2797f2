"""Reachability rules and random graph scenes: the recursive workload shared by the closure,
clingo, Z3 and export tests (positive recursion, and exceptions over recursive atoms)."""

from __future__ import annotations

import random

from golsc_rules.ir import formula as F
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.rules import Citation, Rule, RuleLogic
from golsc_rules.ir.scene import Scene

MUST = F.Modality.MUST


def _must(pred: str, *args: str) -> F.Modal:
    return F.Modal(MUST, F.Atom(pred, args))


def reach_rules(blocked: bool = True, loop: bool = True, free: bool = False) -> list[Rule]:
    """TC-001 an edge reaches; TC-002 reach then an edge reaches (unless the end is Blocked);
    TC-003 reaching oneself is a loop; TC-004 a self-edge is free unless it is a loop."""
    chain = F.Exists("z", F.And((_must("Reach", "x", "z"), F.Atom("Edge", ("z", "y")))))
    rules = [
        Rule("TC-001", "edge", Citation("t"), RuleLogic(("x", "y"), F.Atom("Edge", ("x", "y")),
                                                       (_must("Reach", "x", "y"),)), ()),
        Rule("TC-002", "chain", Citation("t"), RuleLogic(
            ("x", "y"), chain, (_must("Reach", "x", "y"),),
            F.Atom("Blocked", ("y",)) if blocked else None), ())]
    if loop:
        rules.append(Rule("TC-003", "cut", Citation("t"), RuleLogic(
            ("x",), _must("Reach", "x", "x"), (_must("Loop", "x"),)), ()))
    if free:
        rules.append(Rule("TC-004", "free", Citation("t"), RuleLogic(
            ("x",), F.Atom("Edge", ("x", "x")), (_must("Free", "x"),), _must("Loop", "x")), ()))
    return rules


def random_graph(rng: random.Random, most: int) -> Scene:
    """A scene of 2..most nodes n0, n1, ... with random edges and one Blocked node."""
    n = rng.randint(2, most)
    lits = [GroundLiteral(F.Atom("Edge", (f"n{rng.randrange(n)}", f"n{rng.randrange(n)}")))
            for _ in range(rng.randint(1, 2 * n))]
    lits.append(GroundLiteral(F.Atom("Blocked", (f"n{rng.randrange(n)}",))))
    return Scene(tuple((f"n{i}", "node") for i in range(n)), tuple(dict.fromkeys(lits)))
