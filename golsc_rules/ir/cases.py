"""Corpus regression cases: a scene, goals that must follow, goals that must not, and the rules
a proof must use; checked against the vocabulary like any scene."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.ir.corpus import display_path, find_files
from golsc_rules.ir.facts import GroundLiteral, from_english, from_fol
from golsc_rules.ir.scene import Scene, check_arguments, sort_facts, validate_facts
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.syntax.cases import ACase, parse_cases
from golsc_rules.syntax.english import EnglishGrammar, parse_english_facts
from golsc_rules.syntax.source import Source, read_source


@dataclass(frozen=True)
class Goal:
    literal: GroundLiteral
    expected: bool
    by: tuple[str, ...] = ()


@dataclass(frozen=True)
class Case:
    id: str
    title: str
    scene: Scene
    goals: tuple[Goal, ...]
    span: Span | None = None


def build_case(a: ACase, src: Source, vocab: Vocabulary, english: EnglishGrammar | None,
               rule_ids: set[str]) -> tuple[Case | None, list[Diagnostic]]:
    diags: list[Diagnostic] = []
    entities: dict[str, str] = {}
    for name, sort, span in a.entities:
        if sort not in vocab.sorts:
            near = difflib.get_close_matches(sort, list(vocab.sorts), n=1)
            diags.append(error("E133", f"unknown sort {sort!r} for entity {name!r}", span,
                               f"did you mean {near[0]!r}?" if near else "use a declared sort"))
        elif name in entities:
            diags.append(error("E132", f"entity {name!r} is declared twice", span, "keep one"))
        else:
            entities[name] = sort
    facts, d = from_fol(a.facts, vocab)
    diags.extend(d)
    for s in a.english:
        if english is None:
            continue
        try:
            nodes = parse_english_facts(english, vocab, src, s.content_start, s.span.end - 1)
        except GolscError as exc:
            diags.extend(exc.diagnostics)
            continue
        lits, d = from_english(nodes, vocab)
        diags.extend(d)
        facts += lits
    all_facts = sort_facts(vocab, entities) + list(facts)
    declared = frozenset(name for name, _, _ in a.entities)  # a bad sort is reported once
    diags.extend(validate_facts(vocab, entities, all_facts, declared=declared, style="tests"))
    goals = []
    for g in a.goals:
        lits, d = from_fol((g.literal,), vocab)
        diags.extend(d)
        for rid, span in g.by:
            if rid not in rule_ids:
                near = difflib.get_close_matches(rid, sorted(rule_ids), n=1)
                diags.append(error("E141", f"no rule {rid}", span,
                                   (f"did you mean {near[0]}? " if near else "")
                                   + "for a rule of your own, `--extend-rules FILE` adds its "
                                   "file to the corpus"))
        for lit in lits:
            if lit.modality is None:
                diags.append(error("E140", f"goal {lit} is not a conclusion", g.literal.span,
                                   "goals are modal atoms such as MustYield(v1, p1)"))
            diags.extend(check_arguments(vocab, entities, lit, "",
                                         "change the entity's sort or the goal", declared,
                                         "tests"))
            goals.append(Goal(lit, g.expected, tuple(r for r, _ in g.by)))
    if not a.goals:
        diags.append(error("E142", f"test {a.case_id} states no expectation", a.span,
                           "add `expect GOAL` or `reject GOAL`"))
    if diags:
        return None, diags
    scene = Scene(tuple(entities.items()), tuple(dict.fromkeys(all_facts)), src.path)
    return Case(a.case_id, a.title, scene, tuple(goals), a.span), []


def load_cases(paths: list[Path], vocab: Vocabulary, english: EnglishGrammar | None,
               rule_ids: set[str]) -> tuple[list[Case], list[Diagnostic]]:
    """Every case of every .tests file under the paths."""
    cases: list[Case] = []
    diags: list[Diagnostic] = []
    seen: dict[str, Span | None] = {}
    for path in find_files(paths, ".tests"):
        try:
            src = read_source(path, display_path(path))
            parsed = parse_cases(src)
        except GolscError as exc:
            diags.extend(exc.diagnostics)
            continue
        for a in parsed:
            if a.case_id in seen:
                diags.append(error("E143", f"test id {a.case_id} is already used at "
                                   f"{seen[a.case_id]}", a.span, "give it another id"))
                continue
            seen[a.case_id] = a.span
            case, d = build_case(a, src, vocab, english, rule_ids)
            diags.extend(d)
            if case is not None:
                cases.append(case)
    return cases, diags
