"""Scenes: named entities with sorts and ground observable facts, read from JSON and checked.

    {"entities": {"v1": "vehicle", "p1": "pedestrian"},
     "facts": ["InPathOf(p1, v1)", "~CanSee(v1, p1)"]}
"""

from __future__ import annotations

import difflib
import json
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.ir.facts import GroundLiteral, from_fol
from golsc_rules.ir.formula import Atom
from golsc_rules.ir.vocabulary import Never, Vocabulary
from golsc_rules.syntax.fol import parse_literals
from golsc_rules.syntax.source import Source, decode_source

_ENTITY = re.compile(r"^[a-z_][A-Za-z0-9_]*$")
KEYS = ("name", "description", "entities", "facts")
SHAPE = '{"entities": {"v1": "vehicle"}, "facts": ["Stopped(v1)"]}'


@dataclass(frozen=True)
class Scene:
    """Entities (name -> sort) and the reported literals, sort facts included."""

    entities: tuple[tuple[str, str], ...]
    facts: tuple[GroundLiteral, ...]
    path: str = "<scene>"

    @property
    def sorts(self) -> dict[str, str]:
        return dict(self.entities)

    def positive(self) -> tuple[Atom, ...]:
        return tuple(f.atom for f in self.facts if not f.negated)

    def negative(self) -> tuple[Atom, ...]:
        return tuple(f.atom for f in self.facts if f.negated)


def sort_facts(vocab: Vocabulary, entities: dict[str, str]) -> list[GroundLiteral]:
    """Each entity satisfies its sort predicate and those of the sort's ancestors."""
    out = []
    for name, sort in entities.items():
        for s in vocab.ancestors(sort):
            out.append(GroundLiteral(Atom(vocab.sort_predicate(s), (name,))))
    return out


def _locate(src: Source, needle: str, after: int = 0) -> Span:
    at = src.text.find(needle, after)
    return src.span(max(at, 0), max(at, 0) + len(needle))


# ---- where the keys of a JSON file are (scenes and rounds) ----------------------------------
Keys = dict[tuple[str, ...], list[tuple[str, int]]]


def object_keys(text: str) -> Keys:
    """The keys of every JSON object in valid JSON text, by the path of keys leading to the
    object (() for the top level, ("views",) for the views), with their offsets, in file order.
    `json.loads` keeps only the last of a duplicate key; this keeps them all, for locating."""
    out: Keys = {}
    stack: list[tuple[tuple[str, ...], bool]] = []  # (path, is an object) of open containers
    last: str | None = None  # the key whose value comes next
    i = 0
    while i < len(text):
        ch = text[i]
        if ch == '"':
            j = i + 1
            while text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            k = j + 1
            while k < len(text) and text[k] in " \t\r\n":
                k += 1
            if stack and stack[-1][1] and text.startswith(":", k):
                last = json.loads(text[i:j + 1])
                out.setdefault(stack[-1][0], []).append((last, i))
            i = j
        elif ch in "{[":
            path = stack[-1][0] + ((last,) if last is not None and stack[-1][1] else ()) \
                if stack else ()
            stack.append((path, ch == "{"))
            last = None
        elif ch in "}]":
            stack.pop()
        i += 1
    return out


def key_at(keys: Keys, path: tuple[str, ...], key: str, nth: int = 0) -> int:
    """The offset of the `nth` occurrence of `key` in the objects at `path` (0 when absent)."""
    found = [at for k, at in keys.get(path, ()) if k == key]
    return found[min(nth, len(found) - 1)] if found else 0


def key_span(src: Source, keys: Keys, path: tuple[str, ...], key: str) -> Span:
    """The span of `key` (with its quotes) in the objects at `path`."""
    at = key_at(keys, path, key)
    return src.span(at, at + len(key) + 2)


def duplicate_keys(src: Source, keys: Keys, path: tuple[str, ...], noun: str
                   ) -> list[Diagnostic]:
    """E154 for each key given twice in one object at `path`, located at the repeat."""
    out, seen = [], set()
    for key, at in keys.get(path, ()):
        if key in seen:
            out.append(error("E154", f"{noun} {key!r} is given twice (JSON keeps only the last)",
                             src.span(at, at + len(key) + 2), "merge the two into one"))
        seen.add(key)
    return out


def first_char(src: Source) -> Span:
    """The first non-blank character: where a file-wide shape error points."""
    at = len(src.text) - len(src.text.lstrip())
    return src.span(at, at + 1)


def parse_scene(src: Source, vocab: Vocabulary) -> tuple[Scene | None, list[Diagnostic]]:
    """Validate a scene: JSON shape, entity names and sorts, facts, sorts of arguments,
    a fact and its negation, and observable `exclusive` constraints."""
    try:
        data = json.loads(src.text)
    except json.JSONDecodeError as exc:
        return None, [error("E130", f"malformed JSON: {exc.msg}", src.span(exc.pos, exc.pos + 1),
                            f"a scene is {SHAPE}")]
    keys = object_keys(src.text)
    diags = _check_shape(src, keys, data)
    if not isinstance(data, dict) or not isinstance(data.get("entities"), dict):
        return None, diags
    entities, d = check_entities(src, vocab, data["entities"], key_at(keys, (), "entities"))
    diags += d + duplicate_keys(src, keys, ("entities",), "entity")
    facts = list(sort_facts(vocab, entities))
    reported: list[GroundLiteral] = []
    items = data.get("facts")
    pos = key_at(keys, (), "facts", -1)  # JSON keeps the last of a duplicate
    for item in items if isinstance(items, list) else ():
        if not isinstance(item, str):
            diags.append(error("E131", f"a fact must be a string, not {item!r}",
                               _locate(src, json.dumps(item), pos),
                               'write facts as "Pred(a, b)" or "~Pred(a, b)"'))
            continue
        span = _locate(src, f'"{item}"', pos)
        pos = span.end
        lits, d = _parse_fact(src, span, item, vocab)
        diags.extend(d)
        reported.extend(lits)
    facts.extend(reported)
    declared = frozenset(str(k) for k in data["entities"])  # a bad sort is reported once
    diags.extend(validate_facts(vocab, entities, facts, declared=declared))
    if diags:
        return None, diags
    unique = tuple(dict.fromkeys(facts))
    return Scene(tuple(entities.items()), unique, src.path), []


def _check_shape(src: Source, keys: Keys, data: object) -> list[Diagnostic]:
    """E131 for a scene that is not an object, an unknown (or misspelt) key, a missing or
    mistyped part; E154 for a key given twice. Each located at its key, else the file's start."""
    if not isinstance(data, dict):
        return [error("E131", "a scene must be a JSON object", first_char(src), f"write {SHAPE}")]
    out = []
    suggested: set[str] = set()
    for key in data:
        if key in KEYS:
            continue
        near = difflib.get_close_matches(key, KEYS, n=1)
        suggested.update(near)
        hint = (f"did you mean {near[0]!r}?" if near else
                f'a scene has no "{key}": that is a round file (`golsc-rules round`, '
                'docs/rounds.md)' if key in ("views", "rsu") else
                f"the keys of a scene are {', '.join(KEYS)}")
        out.append(error("E131", f"unknown key {key!r} in a scene",
                         key_span(src, keys, (), key), hint))
    for key, kind, noun in (("entities", dict, "an object"), ("facts", list, "a list"),
                            ("name", str, "a string"), ("description", str, "a string")):
        if key in data and not isinstance(data[key], kind):
            out.append(error("E131", f'"{key}" must be {noun}', key_span(src, keys, (), key),
                             f"write {SHAPE}"))
        elif key in ("entities", "facts") and key not in data and key not in suggested:
            out.append(error("E131", f'"{key}" must be {noun} and is missing', first_char(src),
                             f"write {SHAPE}" + (' (an empty scene has "facts": [])'
                                                 if key == "facts" else "")))
    return out + duplicate_keys(src, keys, (), "key")


def check_entities(src: Source, vocab: Vocabulary, raw: dict, after: int = 0
                   ) -> tuple[dict[str, str], list[Diagnostic]]:
    """The well-named entities of known sorts (name -> sort); E132/E133 for the others, located
    at the first occurrence of the name after offset `after` (a scene's or a round's)."""
    diags: list[Diagnostic] = []
    entities: dict[str, str] = {}
    for name, sort in raw.items():
        span = _locate(src, f'"{name}"', after)
        if not isinstance(name, str) or not _ENTITY.match(name):
            diags.append(error("E132", f"bad entity name {name!r}", span,
                               "entity names are lower-case identifiers like v1 or p1"))
        elif not isinstance(sort, str) or sort not in vocab.sorts:
            near = difflib.get_close_matches(str(sort), list(vocab.sorts), n=1)
            diags.append(error("E133", f"unknown sort {sort!r} for entity {name!r}", span,
                               f"did you mean {near[0]!r}?" if near else
                               f"the sorts are: {', '.join(vocab.sorts)}"))
        else:
            entities[name] = sort
    return entities, diags


def _parse_fact(src: Source, span: Span, item: str, vocab: Vocabulary
                ) -> tuple[tuple[GroundLiteral, ...], list[Diagnostic]]:
    try:
        lits = parse_literals(src, span.start + 1, span.start + 1 + len(item))
    except GolscError as exc:
        return (), exc.diagnostics
    if len(lits) != 1:
        return (), [error("E134", "write one fact a string", span, "split the list")]
    return from_fol(lits, vocab)


def validate_facts(vocab: Vocabulary, entities: dict[str, str], facts: list[GroundLiteral],
                   where: str = "the scene", declared: frozenset[str] = frozenset(),
                   style: str = "json") -> list[Diagnostic]:
    """Every fact observable, over declared entities of fitting sorts, and consistent. `where`
    names the facts in the E137 message (a round says "the view of v1"); `declared` holds the
    names declared with a sort already reported as unknown (no E136 for them); `style` is the
    syntax of the file the hints are about ("json" or "tests")."""
    out: list[Diagnostic] = []
    for lit in facts:
        out.extend(_check_fact(vocab, entities, lit, declared, style))
    out.extend(_check_consistency(vocab, facts, where))
    return out


def _check_fact(vocab: Vocabulary, entities: dict[str, str], lit: GroundLiteral,
                declared: frozenset[str] = frozenset(), style: str = "json"
                ) -> list[Diagnostic]:
    pred = vocab.predicates[lit.atom.pred]
    if lit.modality is not None or not pred.observable:
        return [error("E135", f"'{lit}' is not an observable fact: scenes report observations, "
                      "rules conclude duties", lit.span, "remove it from the scene")]
    return check_arguments(vocab, entities, lit, declared=declared, style=style)


def declare_hint(arg: str, sort: str, style: str = "json", noun: str = "") -> str:
    """How to declare entity `arg`, in the syntax of the file it is missing from."""
    if style == "tests":
        return f"declare it under `entities`, e.g. `{arg}: {sort}`"
    if style == "english":
        return f"say what it is, e.g. `{arg} is {noun}.`"
    return f"declare it in \"entities\", e.g. \"{arg}\": \"{sort}\""


def check_arguments(vocab: Vocabulary, entities: dict[str, str], lit: GroundLiteral,
                    declare: str = "", fit: str = "change the entity's sort or the fact",
                    declared: frozenset[str] = frozenset(), style: str = "json"
                    ) -> list[Diagnostic]:
    """E136 for an argument that is not a declared entity, V203 for one of the wrong sort (a
    scene's fact, a test case's goal, a `prove` goal). `declare` replaces the help of E136;
    names in `declared` (declared with an unknown sort, already reported) are skipped."""
    pred = vocab.predicates[lit.atom.pred]
    out = []
    for arg, sort in zip(lit.atom.args, pred.sorts):
        if arg in declared and arg not in entities:
            continue
        if arg not in entities:
            out.append(error("E136", f"unknown entity {arg!r}", lit.span,
                             declare or declare_hint(arg, sort, style, _a(vocab, sort))))
        elif not vocab.is_subsort(entities[arg], sort):
            out.append(error("V203", f"{arg!r} is {_a(vocab, entities[arg])}, but {pred.name} "
                             f"needs {_a(vocab, sort)} here", lit.span, fit))
    return out


def _a(vocab: Vocabulary, sort: str) -> str:
    noun = vocab.sorts[sort].noun
    return ("an " if noun[:1] in "aeiou" else "a ") + noun


def _check_consistency(vocab: Vocabulary, facts: list[GroundLiteral], where: str = "the scene"
                       ) -> list[Diagnostic]:
    pos = {f.atom for f in facts if not f.negated}
    out = []
    for f in facts:
        if f.negated and f.atom in pos:
            out.append(error("E137", f"{where} states both {f.atom.pred}"
                             f"({', '.join(f.atom.args)}) and its negation", f.span,
                             "remove one of them"))
    spans = {f.atom: f.span for f in facts if not f.negated}
    reported: set[frozenset[Atom]] = set()
    for ex in vocab.exclusions:
        if ex.left.modality is not None or ex.right.modality is not None:
            continue
        for a in sorted(pos, key=str):
            if a.pred != ex.left.pred:
                continue
            binding = dict(zip(ex.left.args, a.args))
            if not all(v in binding for v in ex.right.args):
                continue
            other = Atom(ex.right.pred, tuple(binding[v] for v in ex.right.args))
            if other in pos and frozenset((a, other)) not in reported:
                reported.add(frozenset((a, other)))
                where = f" (declared at {ex.span})" if ex.span else ""
                out.append(error("E138", f"{other.pred}({', '.join(other.args)}) and {a.pred}"
                                 f"({', '.join(a.args)}) exclude each other{where}",
                                 spans.get(other) or spans.get(a),
                                 "the vocabulary declares them exclusive; remove one"))
    return out + _check_constraints(vocab, facts)


def constraint_violations(vocab: Vocabulary, facts: list[GroundLiteral]
                          ) -> list[tuple[Never, tuple[GroundLiteral, ...]]]:
    """Each instance of a `never` constraint whose literals are all among the facts, once per
    set of facts (a symmetric constraint is reported once), in the constraints' order."""
    index: dict[str, list[GroundLiteral]] = {}
    for f in dict.fromkeys(facts):
        if f.modality is None:
            index.setdefault(("~" if f.negated else "") + f.atom.pred, []).append(f)
    seen: set[frozenset[GroundLiteral]] = set()
    out: list[tuple[Never, tuple[GroundLiteral, ...]]] = []
    for c in vocab.constraints:
        for found in _instances(c, 0, {}, index):
            key = frozenset(found)
            if key not in seen:
                seen.add(key)
                out.append((c, found))
    return out


def _instances(c: Never, i: int, env: dict[str, str], index: dict[str, list[GroundLiteral]]
               ) -> list[tuple[GroundLiteral, ...]]:
    """The facts that match literals i.. of c under env (a small backtracking join)."""
    if i == len(c.lits):
        return [()]
    lit = c.lits[i]
    out: list[tuple[GroundLiteral, ...]] = []
    for f in index.get(lit.name, ()):
        new = dict(env)
        if all(new.setdefault(v, a) == a for v, a in zip(lit.pattern.args, f.atom.args)):
            out.extend((f, *rest) for rest in _instances(c, i + 1, new, index))
    return out


def _check_constraints(vocab: Vocabulary, facts: list[GroundLiteral]) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    for c, found in constraint_violations(vocab, facts):
        where = f" (declared at {c.span})" if c.span else ""
        span = next((f.span for f in reversed(found) if f.span is not None), None)
        out.append(error("E139", f"{', '.join(str(f) for f in found)} break the constraint "
                         f"`{c}`{where}", span, "the vocabulary says these facts cannot hold "
                         "together; correct the scene, or the constraint if the scene is right"))
    return out


def read_source_file(path: Path, display: str | None = None
                     ) -> tuple[Source | None, list[Diagnostic]]:
    """A file's text as a `Source`, or the diagnostic that says why it cannot be read (E110,
    or a decoding error): scenes and rounds alike."""
    try:
        if str(path) == "-":  # standard input
            return decode_source(sys.stdin.buffer.read(),
                                 "<stdin>" if display in (None, "-") else display), []
        return decode_source(path.read_bytes(), display or str(path)), []
    except GolscError as exc:
        return None, exc.diagnostics
    except OSError as exc:
        return None, [error("E110", f"cannot read {path}: {exc.strerror}", None, "check the path")]


def load_scene(path: Path, vocab: Vocabulary, display: str | None = None
               ) -> tuple[Scene | None, list[Diagnostic]]:
    """Read and validate a scene file: a JSON object, or English fact sentences (the format
    `facts` reads) when the text does not start with `{`; `-` is standard input."""
    src, diags = read_source_file(path, display)
    if src is None:
        return None, diags
    if src.text.lstrip().startswith("{"):
        return parse_scene(src, vocab)
    return parse_english_scene(src, vocab)


def parse_english_scene(src: Source, vocab: Vocabulary) -> tuple[Scene | None, list[Diagnostic]]:
    """A scene written as English fact sentences: `v1 is a vehicle. v1 is stopped.`; the
    sort sentences declare the entities."""
    from golsc_rules.ir.facts import from_english
    from golsc_rules.syntax.english import build_english, parse_english_facts

    try:
        nodes = parse_english_facts(build_english(vocab), vocab, src)
    except GolscError as exc:
        return None, exc.diagnostics
    lits, diags = from_english(nodes, vocab)
    if diags:
        return None, diags
    return scene_of_literals(vocab, list(lits), src.path, "english")


def scene_entities(vocab: Vocabulary, lits: list[GroundLiteral]) -> dict[str, str]:
    """name -> sort, from the positive sort facts (`Vehicle(v1)`): the most specific sort of
    each entity, in the order the entities first appear."""
    by_pred = {vocab.sort_predicate(s): s for s in vocab.sorts}
    sorts: dict[str, list[str]] = {}
    for lit in lits:
        if not lit.negated and lit.modality is None and lit.atom.pred in by_pred:
            sorts.setdefault(lit.atom.args[0], []).append(by_pred[lit.atom.pred])
    return {name: next((s for s in found if all(vocab.is_subsort(s, o) for o in found)),
                       found[0]) for name, found in sorts.items()}


def scene_of_literals(vocab: Vocabulary, lits: list[GroundLiteral], path: str,
                      style: str = "json") -> tuple[Scene | None, list[Diagnostic]]:
    """A checked scene from ground facts whose sort facts declare the entities."""
    entities = scene_entities(vocab, lits)
    facts = list(dict.fromkeys([*sort_facts(vocab, entities), *lits]))
    diags = validate_facts(vocab, entities, facts, style=style)
    return (None, diags) if diags else (Scene(tuple(entities.items()), tuple(facts), path), [])


def scene_json(vocab: Vocabulary, lits: list[GroundLiteral]) -> dict[str, object]:
    """The JSON scene object of ground facts (what `facts --as json` writes): the entities
    from the sort facts, the other facts as strings."""
    entities = scene_entities(vocab, lits)
    implied = set(sort_facts(vocab, entities))
    return {"entities": entities, "facts": [str(x) for x in lits if x not in implied]}
