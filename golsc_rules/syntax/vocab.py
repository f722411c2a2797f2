"""The vocabulary front end: .vocab files -> declarations with spans."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedInput

from golsc_rules.errors import GolscError, Span
from golsc_rules.resources import grammar_path
from golsc_rules.syntax.errors import parse_error
from golsc_rules.syntax.source import Source


@dataclass(frozen=True)
class SortDecl:
    name: str
    parent: str | None
    noun: str
    span: Span
    parent_span: Span | None = None


@dataclass(frozen=True)
class DisjointDecl:
    sorts: tuple[tuple[str, Span], ...]
    span: Span


@dataclass(frozen=True)
class PredicateDecl:
    kind: str
    name: str
    sorts: tuple[tuple[str, Span], ...]
    fields: tuple[tuple[str, str, Span], ...]
    span: Span
    name_span: Span


@dataclass(frozen=True)
class VLit:
    modality: str | None
    pred: str
    args: tuple[str, ...]
    span: Span


@dataclass(frozen=True)
class ExclusiveDecl:
    left: VLit
    right: VLit
    span: Span


@dataclass(frozen=True)
class CLit:
    """A literal of an integrity constraint: an observable atom, `~` for reported false."""

    negated: bool
    pred: str
    args: tuple[str, ...]
    span: Span


@dataclass(frozen=True)
class NeverDecl:
    """`never A & B & ...` (the literals are never reported together); `constraint A & B -> C`
    is read as `never A & B & ~C` (`implies` keeps the consequent's position for messages)."""

    lits: tuple[CLit, ...]
    span: Span
    implies: bool = False


@dataclass(frozen=True)
class VocabFile:
    path: str
    items: tuple[Any, ...] = field(default=())


@lru_cache(maxsize=1)
def _parser() -> Lark:
    text = grammar_path("vocab.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer="contextual", propagate_positions=True, cache=True,
                maybe_placeholders=False)


class _ToDecls(Transformer[Token, Any]):
    def __init__(self, src: Source) -> None:
        super().__init__()
        self.src = src

    def _ts(self, tok: Token) -> Span:
        return self.src.span(tok.start_pos or 0, tok.end_pos or 0)

    def _ms(self, meta: Any) -> Span:
        return self.src.span(meta.start_pos, meta.end_pos)

    @v_args(meta=True)
    def sort_decl(self, meta: Any, items: list[Token]) -> SortDecl:
        if len(items) == 3:
            return SortDecl(str(items[0]), str(items[1]), str(items[2])[1:-1], self._ms(meta),
                            self._ts(items[1]))
        return SortDecl(str(items[0]), None, str(items[1])[1:-1], self._ms(meta))

    @v_args(meta=True)
    def disjoint_decl(self, meta: Any, items: list[Token]) -> DisjointDecl:
        return DisjointDecl(tuple((str(t), self._ts(t)) for t in items), self._ms(meta))

    def pfield(self, items: list[Token]) -> tuple[str, str, Span]:
        return (str(items[0]), str(items[1])[1:-1], self._ts(items[1]))

    @v_args(meta=True)
    def predicate_decl(self, meta: Any, items: list[Any]) -> PredicateDecl:
        kind, name, *rest = items
        sorts = tuple((str(t), self._ts(t)) for t in rest if isinstance(t, Token))
        fields = tuple(f for f in rest if isinstance(f, tuple))
        return PredicateDecl(str(kind), str(name), sorts, fields, self._ms(meta), self._ts(name))

    @v_args(meta=True)
    def vlit(self, meta: Any, items: list[Token]) -> VLit:
        modality = None
        if items[0].type == "MODAL":
            modality = str(items[0])
            items = items[1:]
        return VLit(modality, str(items[0]), tuple(str(t) for t in items[1:]), self._ms(meta))

    @v_args(meta=True)
    def vlit_not(self, meta: Any, items: list[Token]) -> VLit:
        return VLit("must_not", str(items[2]), tuple(str(t) for t in items[3:]), self._ms(meta))

    @v_args(meta=True)
    def exclusive_decl(self, meta: Any, items: list[VLit]) -> ExclusiveDecl:
        return ExclusiveDecl(items[0], items[1], self._ms(meta))

    @v_args(meta=True)
    def clit(self, meta: Any, items: list[Token]) -> CLit:
        negated = items[0].type == "TILDE"
        rest = items[1:] if negated else items
        return CLit(negated, str(rest[0]), tuple(str(t) for t in rest[1:]), self._ms(meta))

    @v_args(meta=True)
    def never_decl(self, meta: Any, items: list[CLit]) -> NeverDecl:
        return NeverDecl(tuple(items), self._ms(meta))

    @v_args(meta=True)
    def constraint_decl(self, meta: Any, items: list[CLit]) -> NeverDecl:
        *body, last = items
        flipped = CLit(not last.negated, last.pred, last.args, last.span)
        return NeverDecl((*body, flipped), self._ms(meta), True)

    def start(self, items: list[Any]) -> tuple[Any, ...]:
        return tuple(items)


def parse_vocab_file(src: Source) -> VocabFile:
    """Parse one .vocab file into its declarations."""
    try:
        tree = _parser().parse(src.text)
    except UnexpectedInput as exc:
        raise GolscError(parse_error(exc, src, 0, "vocabulary file")) from None
    return VocabFile(src.path, _ToDecls(src).transform(tree))
