"""Seeded random rounds over a vocabulary: a random valid scene (closure/generate.py) whose facts
are split among the views of some of its vehicles, with some overlap.

`random_round` returns the round's JSON object; the same arguments give the same object, and
`json.dumps` of it the same text, byte for byte. It parses back (`ir.rounds.parse_round`) with
no diagnostics: the scene is valid, so every view is; `disagreements` adds the opposite report
of some facts to another view (sensor disagreement, which rounds record and fusion resolves).
"""

from __future__ import annotations

import random

from golsc_rules.closure.generate import random_scene
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.program import Program
from golsc_rules.ir.rounds import VEHICLE
from golsc_rules.ir.vocabulary import Vocabulary

NO_RULES = Program((), (), ())
OWN = 0.7  # chance that a fact mentioning a view owner goes to that owner's view
OVERLAP = 0.3  # chance that a fact is reported by a second view too


def random_round(vocab: Vocabulary, rng_seed: int, vehicles: int = 3, entities: int = 8,
                 facts: int = 60, program: Program | None = None, disagreements: int = 0
                 ) -> dict:
    """A random round: `entities` entities (more when the scene has fewer than `vehicles`
    vehicles: those are added, with empty views at first), at most `facts` reported facts split
    among the views. With `program`, some facts plant rule bodies so that rules fire."""
    rng = random.Random(rng_seed)
    scene = random_scene(vocab, program or NO_RULES, rng, entities,
                         facts_per_entity=facts / max(entities, 1))
    sorts = dict(scene.entities)
    owners = [e for e, s in sorts.items() if vocab.is_subsort(s, VEHICLE)][:vehicles]
    while len(owners) < vehicles:
        name = f"e{len(sorts)}"
        sorts[name] = VEHICLE
        owners.append(name)
    # random_scene may relate an entity to itself (`ArrivedSameTime(e5, e5)`, and
    # `Following(e1, e1)`, which an exclusive constraint forbids: E138): no sensor reports
    # that, so such facts are left out
    reported = [f for f in scene.facts if vocab.predicates[f.atom.pred].sort_of is None
                and len(set(f.atom.args)) == len(f.atom.args)][:facts]
    views = _split(reported, owners, rng)
    _disagree(views, reported, disagreements, rng)
    return {"name": f"random-{rng_seed}",
            "description": f"seeded random round: seed {rng_seed}, {vehicles} vehicles, "
                           f"{entities} entities, {facts} facts",
            "entities": sorts,
            "views": {o: [str(f) for f in views[o]] for o in owners}}


def _split(facts: list[GroundLiteral], owners: list[str], rng: random.Random
           ) -> dict[str, list[GroundLiteral]]:
    """Each fact to one view (preferably of a vehicle it mentions), some to a second one."""
    views: dict[str, list[GroundLiteral]] = {o: [] for o in owners}
    for f in facts:
        mine = [o for o in owners if o in f.atom.args]
        first = rng.choice(mine) if mine and rng.random() < OWN else rng.choice(owners)
        views[first].append(f)
        others = [o for o in owners if o != first]
        if others and rng.random() < OVERLAP:
            views[rng.choice(others)].append(f)
    return views


def _disagree(views: dict[str, list[GroundLiteral]], facts: list[GroundLiteral], n: int,
              rng: random.Random) -> None:
    """Up to `n` positive facts also reported false by a view that does not report them (a
    negative report breaks no `exclusive` constraint, so each view stays valid)."""
    positive = [f for f in facts if not f.negated]
    for f in rng.sample(positive, min(n, len(positive))):
        others = [o for o, lits in views.items() if f not in lits]
        if others:
            views[rng.choice(others)].append(GroundLiteral(f.atom, True))
