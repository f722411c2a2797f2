"""Rounds: one scene seen by several vehicles (and the roadside unit), read from JSON and checked.

    {"entities": {"v1": "vehicle", "v2": "vehicle", "p1": "pedestrian"},
     "views": {"v1": ["~CanSee(v1, p1)"], "v2": ["InPathOf(p1, v1)"]},
     "rsu": ["Stopped(v2)"]}

Each view is validated like a scene's facts (docs/rounds.md). Two sources that disagree (one
reports P(a), another ~P(a); or their facts break an `exclusive` constraint only together) are
sensor disagreement: recorded in the Round, resolved by `comm.fusion`, never an error.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, Span, error
from golsc_rules.ir.facts import GroundLiteral
from golsc_rules.ir.formula import Atom
from golsc_rules.ir.scene import (
    Keys,
    _locate,
    _parse_fact,
    check_entities,
    constraint_violations,
    duplicate_keys,
    first_char,
    key_at,
    key_span,
    object_keys,
    read_source_file,
    sort_facts,
    validate_facts,
)
from golsc_rules.ir.vocabulary import Exclusion, Pattern, Vocabulary
from golsc_rules.syntax.source import Source

RSU = "rsu"  # the roadside unit's name among the sources
VEHICLE = "vehicle"  # the sort whose members (and subsorts') have views
KEYS = ("name", "description", "entities", "views", "rsu")
SHAPE = '{"entities": {"v1": "vehicle"}, "views": {"v1": ["Stopped(v1)"]}}'

Sources = Sequence[tuple[str, Sequence[GroundLiteral]]]


@dataclass(frozen=True)
class Disagreement:
    """Literals that cannot all hold, each reported by some of the sources."""

    atoms: tuple[GroundLiteral, ...]  # P(a), ~P(a) (negation) or two exclusive atoms
    sources: tuple[tuple[str, ...], ...]  # for each literal, who reported it
    kind: str  # "negation", "exclusive" or "constraint" (a two-literal `never`)

    def __str__(self) -> str:
        return " vs ".join(f"{a} ({', '.join(s)})" for a, s in zip(self.atoms, self.sources))


@dataclass(frozen=True)
class Round:
    """The entities and what each vehicle (and the roadside unit) reports about them."""

    entities: tuple[tuple[str, str], ...]
    views: tuple[tuple[str, tuple[GroundLiteral, ...]], ...]  # reported literals, file order
    rsu: tuple[GroundLiteral, ...]
    disagreements: tuple[Disagreement, ...]
    path: str = "<round>"
    name: str = ""
    description: str = ""
    # entity -> its sort facts (scene.sort_facts), so that views need no vocabulary
    sort_facts: tuple[tuple[str, tuple[GroundLiteral, ...]], ...] = ()

    @property
    def vehicles(self) -> tuple[str, ...]:
        """The view owners, in file order."""
        return tuple(v for v, _ in self.views)

    @property
    def sorts(self) -> dict[str, str]:
        return dict(self.entities)

    def view(self, vehicle: str) -> tuple[GroundLiteral, ...]:
        """What `vehicle` knows: the sort facts of itself and of every entity its view
        mentions (in declaration order), then its reported literals."""
        found = dict(self.views).get(vehicle)
        if found is None:
            raise KeyError(f"{vehicle!r} has no view in {self.path}")
        return self._knowledge({vehicle}, found)

    def rsu_view(self) -> tuple[GroundLiteral, ...]:
        """The roadside unit's own facts, with the sort facts of the entities they mention."""
        return self._knowledge(set(), self.rsu)

    def sources(self) -> tuple[tuple[str, tuple[GroundLiteral, ...]], ...]:
        """Every view (as `view` gives it), then ("rsu", `rsu_view()`) when it reports facts."""
        out = [(v, self.view(v)) for v in self.vehicles]
        if self.rsu:
            out.append((RSU, self.rsu_view()))
        return tuple(out)

    def _knowledge(self, owners: set[str], lits: tuple[GroundLiteral, ...]
                   ) -> tuple[GroundLiteral, ...]:
        names = owners | {a for lit in lits for a in lit.atom.args}
        known = [f for e, facts in self.sort_facts if e in names for f in facts]
        return tuple(dict.fromkeys([*known, *lits]))


# ---- disagreement ------------------------------------------------------------------------------
def find_disagreements(vocab: Vocabulary | None, sources: Sources) -> tuple[Disagreement, ...]:
    """Literal against its negation, and atoms that break an observable `exclusive` constraint
    of `vocab` (none without one), across all the sources; sorted by their literals' text."""
    pos: dict[Atom, list[str]] = {}
    neg: dict[Atom, list[str]] = {}
    first: dict[GroundLiteral, GroundLiteral] = {}
    for name, lits in sources:
        for lit in lits:
            if lit.modality is not None:
                continue
            who = (neg if lit.negated else pos).setdefault(lit.atom, [])
            if name not in who:
                who.append(name)
            first.setdefault(lit, lit)
    out = [Disagreement((first[GroundLiteral(a)], first[GroundLiteral(a, True)]),
                        (tuple(pos[a]), tuple(neg[a])), "negation") for a in pos if a in neg]
    if vocab is not None:
        for a, b, _ in exclusive_pairs(vocab, pos):
            x, y = sorted((a, b), key=_text)
            out.append(Disagreement((first[GroundLiteral(x)], first[GroundLiteral(y)]),
                                    (tuple(pos[x]), tuple(pos[y])), "exclusive"))
        out.extend(_constraint_disagreements(vocab, first, pos, neg))
    return tuple(sorted(out, key=lambda d: (tuple(str(a) for a in d.atoms), d.kind)))


def _constraint_disagreements(vocab: Vocabulary, first: dict[GroundLiteral, GroundLiteral],
                              pos: dict[Atom, list[str]], neg: dict[Atom, list[str]]
                              ) -> list[Disagreement]:
    """Two literals of different sources that a two-literal `never` forbids together (fusion
    keeps one of two; a longer constraint broken only across sources is not recorded)."""
    out = []
    for _, found in constraint_violations(vocab, list(first)):
        if len(found) != 2 or found[0] == found[1]:
            continue
        x, y = sorted(found, key=str)
        who = tuple(tuple((neg if f.negated else pos)[f.atom]) for f in (x, y))
        out.append(Disagreement((first[x], first[y]), who, "constraint"))
    return out


def exclusive_pairs(vocab: Vocabulary, atoms: Iterable[Atom]
                    ) -> list[tuple[Atom, Atom, Exclusion]]:
    """Each pair of the atoms that an observable `exclusive` constraint forbids, once, with the
    constraint (matched from either side, so `Circulating(x), Oncoming(x, y)` is found too)."""
    present = list(dict.fromkeys(atoms))
    by_pred: dict[str, list[Atom]] = {}
    for a in present:
        by_pred.setdefault(a.pred, []).append(a)
    seen: set[frozenset[Atom]] = set()
    out = []
    for ex in vocab.exclusions:
        if ex.left.modality is not None or ex.right.modality is not None:
            continue
        # the right side's atoms by the values of the places the left side binds
        bound = [i for i, var in enumerate(ex.right.args) if var in ex.left.args]
        index: dict[tuple[str, ...], list[Atom]] = {}
        for b in by_pred.get(ex.right.pred, ()):
            index.setdefault(tuple(b.args[i] for i in bound), []).append(b)
        for a in by_pred.get(ex.left.pred, ()) if index else ():
            binding = _match(ex.left, a, {})
            if binding is None:
                continue
            for b in index.get(tuple(binding[ex.right.args[i]] for i in bound), ()):
                pair = frozenset((a, b))
                if a != b and pair not in seen and _match(ex.right, b, binding) is not None:
                    seen.add(pair)
                    out.append((a, b, ex))
    return out


def _match(pattern: Pattern, atom: Atom, binding: dict[str, str]) -> dict[str, str] | None:
    out = dict(binding)
    for var, value in zip(pattern.args, atom.args):
        if out.setdefault(var, value) != value:
            return None
    return out


def _text(atom: Atom) -> str:
    return f"{atom.pred}({', '.join(atom.args)})"


# ---- parsing -----------------------------------------------------------------------------------
def parse_round(src: Source, vocab: Vocabulary) -> tuple[Round | None, list[Diagnostic]]:
    """Validate a round: JSON shape, entities, view owners, each view's facts (as a scene's),
    the roadside unit's facts; record the disagreements between the sources."""
    try:
        data = json.loads(src.text)
    except json.JSONDecodeError as exc:
        return None, [error("E130", f"malformed JSON: {exc.msg}", src.span(exc.pos, exc.pos + 1),
                            f"a round is {SHAPE}")]
    keys = object_keys(src.text)
    diags, readable = _check_shape(src, keys, data)
    if not readable or not isinstance(data, dict):
        return None, diags
    entities, d = check_entities(src, vocab, data["entities"], key_at(keys, (), "entities"))
    diags += d + duplicate_keys(src, keys, ("entities",), "entity")
    all_sorts = sort_facts(vocab, entities)
    views: list[tuple[str, tuple[GroundLiteral, ...]]] = []
    diags += duplicate_keys(src, keys, ("views",), "view")
    for owner, items in data["views"].items():
        at = key_at(keys, ("views",), owner, -1)  # JSON keeps the last of a duplicate
        span = src.span(at, at + len(owner) + 2)
        diags += _check_owner(vocab, owner, data["entities"], entities, span)
        where = f"the view of {owner}"
        lits, d = _facts(src, vocab, items, span, where)
        diags += d + _validate(vocab, entities, all_sorts, lits, where)
        views.append((owner, lits))
    rsu: tuple[GroundLiteral, ...] = ()
    if isinstance(data.get("rsu"), list):
        where = "the roadside unit's facts"
        rsu, d = _facts(src, vocab, data["rsu"], key_span(src, keys, (), "rsu"), where)
        diags += d + _validate(vocab, entities, all_sorts, rsu, where)
    if diags:
        return None, diags
    by_entity: dict[str, list[GroundLiteral]] = {}
    for lit in all_sorts:
        by_entity.setdefault(lit.atom.args[0], []).append(lit)
    rnd = Round(tuple(entities.items()), tuple(views), rsu, (), src.path,
                _text_field(data, "name"), _text_field(data, "description"),
                tuple((e, tuple(by_entity.get(e, ()))) for e in entities))
    return _with_disagreements(rnd, vocab), []


def _with_disagreements(rnd: Round, vocab: Vocabulary) -> Round:
    return Round(rnd.entities, rnd.views, rnd.rsu, find_disagreements(vocab, rnd.sources()),
                 rnd.path, rnd.name, rnd.description, rnd.sort_facts)


def _check_shape(src: Source, keys: Keys, data: object) -> tuple[list[Diagnostic], bool]:
    """E150 for what is not a round's shape, E153 for a round without views; and whether the
    round can be read on (an object with an "entities" object and a non-empty "views" one)."""
    if not isinstance(data, dict):
        return [error("E150", "a round must be a JSON object", first_char(src),
                      f"write {SHAPE}")], False
    out = []
    for key in data:
        if key not in KEYS:
            hint = ('a round has no "facts": put each fact in the view of a vehicle that '
                    'perceives it, or in "rsu"') if key == "facts" else \
                f"the keys of a round are {', '.join(KEYS)}"
            out.append(error("E150", f"unknown key {key!r} in a round",
                             key_span(src, keys, (), key), hint))
    readable = True
    for key, kind, noun in (("entities", dict, "an object"), ("views", dict, "an object"),
                            ("rsu", list, "a list"), ("name", str, "a string"),
                            ("description", str, "a string")):
        required = key in ("entities", "views")
        if (required and key not in data) or (key in data and not isinstance(data[key], kind)):
            where = key_span(src, keys, (), key) if key in data else first_char(src)
            out.append(error("E150", f'"{key}" must be {noun}' + (" and is missing" if
                             key not in data else ""), where, f"write {SHAPE}"))
            readable = readable and not required
    out += duplicate_keys(src, keys, (), "key")
    if readable and not data["views"]:
        out.append(error("E153", "the round has no views", key_span(src, keys, (), "views"),
                         'give at least one vehicle\'s view: "views": {"v1": ["Stopped(v1)"]}'))
        readable = False
    return out, readable


def _text_field(data: dict, key: str) -> str:
    value = data.get(key, "")
    return value if isinstance(value, str) else ""


def _check_owner(vocab: Vocabulary, owner: str, declared: dict, entities: dict[str, str],
                 span: Span) -> list[Diagnostic]:
    if owner not in declared:
        return [error("E151", f"a view for {owner!r}, which is not a declared entity", span,
                      f'declare it in "entities", e.g. "{owner}": "{VEHICLE}"')]
    if owner == RSU:
        return [error("E155", f"{owner!r} names the roadside unit: a vehicle cannot have it",
                      span, 'rename the vehicle; the roadside unit\'s facts go in "rsu"')]
    sort = entities.get(owner)
    if sort is not None and not vocab.is_subsort(sort, VEHICLE):
        noun = vocab.sorts[sort].noun
        return [error("E152", f"{owner!r} is {'an' if noun[:1] in 'aeiou' else 'a'} {noun}: "
                      "only vehicles have views", span,
                      'put what is known about it in the view of a vehicle that perceives it, '
                      'or in "rsu"')]
    return []


def _facts(src: Source, vocab: Vocabulary, items: object, key: Span, where: str
           ) -> tuple[tuple[GroundLiteral, ...], list[Diagnostic]]:
    """Parse one source's list of fact strings, located after its key."""
    if not isinstance(items, list):
        return (), [error("E150", f"{where} must be a list of facts", key,
                          'write a list of strings: ["Stopped(v1)", "~CanSee(v1, p1)"]')]
    lits: list[GroundLiteral] = []
    diags: list[Diagnostic] = []
    cursor = key.end
    for item in items:
        span = _locate(src, f'"{item}"' if isinstance(item, str) else json.dumps(item), cursor)
        cursor = max(cursor, span.end)
        if not isinstance(item, str):
            diags.append(error("E150", f"a fact must be a string, not {item!r}", span,
                               'write facts as "Pred(a, b)" or "~Pred(a, b)"'))
            continue
        found, d = _parse_fact(src, span, item, vocab)
        diags += d
        lits += found
    return tuple(dict.fromkeys(lits)), diags


def _validate(vocab: Vocabulary, entities: dict[str, str], all_sorts: list[GroundLiteral],
              lits: tuple[GroundLiteral, ...], where: str) -> list[Diagnostic]:
    """As a scene's facts (E135, E136, V203, E137, E138), plus the exclusive constraints that
    scene.py does not check: those whose right side has a variable its left side lacks."""
    mentioned = {a for lit in lits for a in lit.atom.args}
    known = [f for f in all_sorts if f.atom.args[0] in mentioned]
    out = validate_facts(vocab, entities, [*known, *lits], where)
    spans = {lit.atom: lit.span for lit in lits if not lit.negated}
    for a, b, ex in exclusive_pairs(vocab, spans):
        if set(ex.right.args) <= set(ex.left.args):
            continue  # scene.py reports these
        declared = f" (declared at {ex.span})" if ex.span else ""
        out.append(error("E138", f"{_text(a)} and {_text(b)} exclude each other{declared}",
                         spans[b] or spans[a], "the vocabulary declares them exclusive; "
                         "remove one"))
    return out


def load_round(path: Path, vocab: Vocabulary, display: str | None = None
               ) -> tuple[Round | None, list[Diagnostic]]:
    """Read and validate a round file."""
    src, diags = read_source_file(path, display)
    return (None, diags) if src is None else parse_round(src, vocab)
