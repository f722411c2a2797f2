"""What a name in a rule, vocabulary or test file refers to: a predicate, a sort or a rule id,
its declaration, hover text and the names to complete. Positions here are 0-based lines and
code points; server.py converts them to the protocol's UTF-16 units."""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

from golsc_rules.errors import Span
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.vocabulary import Predicate, Sort, Vocabulary

Place = Callable[[Span], str]  # how a span is named in hover text (the real file, not a copy)
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_'-]*")


@dataclass(frozen=True)
class Word:
    text: str
    line: int
    start: int
    end: int


@dataclass(frozen=True)
class Completion:
    label: str
    kind: str  # "predicate" or "sort"
    detail: str
    documentation: str


def word_at(text: str, line: int, column: int) -> Word | None:
    """The name under (or just before) the cursor."""
    lines = text.split("\n")
    if not 0 <= line < len(lines):
        return None
    for m in _NAME.finditer(lines[line]):
        if m.start() <= column <= m.end():
            name = m.group(0).rstrip("-'")
            return Word(name, line, m.start(), m.start() + len(name))
    return None


def _predicate(vocab: Vocabulary, name: str) -> tuple[str, Predicate] | None:
    """A predicate by name, or by its modal name (`MustYield` -> 'must', Yield)."""
    p = vocab.get(name)
    if p is not None:
        return "", p
    split = vocab.split_modal_name(name)
    if split is None:
        return None
    modality, base = split
    return modality.value.replace("_", " "), vocab.predicates[base]


def signature(p: Predicate) -> str:
    return f"{p.name}({', '.join(p.sorts)})"


def _predicate_hover(p: Predicate, modal: str, place: Place) -> str:
    slots = tuple(f"{{{i + 1}}}" for i in range(p.arity))
    kind = f"sort predicate of `{p.sort_of}`" if p.sort_of else p.kind
    out = [f"**{p.name}**`({', '.join(p.sorts)})` · {kind}", "",
           f"reads: \"{p.template.render(slots, modal or None)}\"", "", f"means: {p.meaning}"]
    if p.threshold:
        out += ["", f"threshold: {p.threshold}"]
    if modal:
        out += ["", f"`{modal}` {p.name}: the modal name of the action"]
    if p.span is not None:
        out += ["", f"declared at {place(p.span)}"]
    return "\n".join(out)


def _sort_hover(s: Sort, vocab: Vocabulary, place: Place) -> str:
    chain = " < ".join(vocab.ancestors(s.name))
    subs = sorted(t.name for t in vocab.sorts.values() if t.parent == s.name)
    out = [f"**{s.name}** · sort", "", f"noun: \"{s.noun}\"; predicate: `{s.predicate}(x)`",
           "", f"`{chain}`"]
    if subs:
        out += ["", f"subsorts: {', '.join(subs)}"]
    if s.span is not None:
        out += ["", f"declared at {place(s.span)}"]
    return "\n".join(out)


def _rule_hover(corpus: Corpus, rule_id: str, place: Place) -> str | None:
    from golsc_rules.render.fol import rule_text

    found = next((a for a, _ in corpus.ast_rules if a.rule_id == rule_id), None)
    if found is None:
        return None
    out = [f"**{rule_id}** {found.title.value}"]
    if found.handbook:
        out += ["", f"handbook: {found.handbook[0].value}"]
    rule = corpus.rule(rule_id)
    if rule is not None:
        out += ["", "```", rule_text(rule.logic), "```"]
    out += ["", f"defined at {place(found.id_span)}"]
    return "\n".join(out)


def hover(corpus: Corpus, name: str, place: Place = str) -> str | None:
    """Markdown about the name: a predicate's sorts, template and meaning; a sort's noun and
    parents; a rule's title, citation and formula."""
    vocab = corpus.vocabulary
    found = _predicate(vocab, name)
    if found is not None:
        return _predicate_hover(found[1], found[0], place)
    if name in vocab.sorts:
        return _sort_hover(vocab.sorts[name], vocab, place)
    return _rule_hover(corpus, name, place)


def declaration(corpus: Corpus, name: str) -> Span | None:
    """Where the name is declared: a predicate's or sort's declaration, a rule's id."""
    vocab = corpus.vocabulary
    found = _predicate(vocab, name)
    if found is not None:
        return found[1].span
    if name in vocab.sorts:
        return vocab.sorts[name].span
    return next((a.id_span for a, _ in corpus.ast_rules if a.rule_id == name), None)


def completions(vocab: Vocabulary, prefix: str = "") -> list[Completion]:
    """The predicate and sort names starting with the prefix (case-insensitive), sorted."""
    low = prefix.lower()
    out = [Completion(p.name, "predicate", signature(p), p.meaning)
           for p in vocab.predicates.values() if p.name.lower().startswith(low)]
    out += [Completion(s.name, "sort", f"sort {s.name}" + (f" < {s.parent}" if s.parent else ""),
                       s.noun) for s in vocab.sorts.values() if s.name.lower().startswith(low)]
    return sorted(out, key=lambda c: (c.kind, c.label))
