"""The front end of corpus regression test files (*.tests) -> parsed cases with spans."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedInput

from golsc_rules.errors import GolscError, Span
from golsc_rules.resources import grammar_path
from golsc_rules.syntax import ast
from golsc_rules.syntax.errors import parse_error
from golsc_rules.syntax.source import Source, check_depth


@dataclass(frozen=True)
class AGoal:
    literal: ast.ALiteral
    by: tuple[tuple[str, Span], ...]
    expected: bool  # True: must follow; False: must not follow


@dataclass(frozen=True)
class ACase:
    case_id: str
    title: str
    entities: tuple[tuple[str, str, Span], ...]
    facts: tuple[ast.ALiteral, ...]
    english: tuple[ast.AString, ...]
    goals: tuple[AGoal, ...]
    span: Span


@lru_cache(maxsize=1)
def _parser() -> Lark:
    text = grammar_path("tests.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer="contextual", propagate_positions=True, cache=True,
                start="file", maybe_placeholders=False)


class _ToCases(Transformer[Token, Any]):
    def __init__(self, src: Source) -> None:
        super().__init__()
        self.src = src

    def _ts(self, tok: Token) -> Span:
        return self.src.span(tok.start_pos or 0, tok.end_pos or 0)

    def _ms(self, meta: Any) -> Span:
        return self.src.span(meta.start_pos, meta.end_pos)

    @v_args(meta=True)
    def atom(self, meta: Any, items: list[Token]) -> ast.AAtom:
        name, *args = items
        return ast.AAtom(str(name), tuple(ast.Name(str(a), self._ts(a)) for a in args),
                         self._ms(meta), self._ts(name))

    @v_args(meta=True)
    def literal(self, meta: Any, items: list[Any]) -> ast.ALiteral:
        return ast.ALiteral(items[-1], len(items) == 2, None, self._ms(meta))

    @v_args(meta=True)
    def goal(self, meta: Any, items: list[Any]) -> ast.ALiteral:
        return ast.ALiteral(items[1], False, str(items[0]), self._ms(meta))

    @v_args(meta=True)
    def goal_not(self, meta: Any, items: list[Any]) -> ast.ALiteral:
        return ast.ALiteral(items[2], False, "must_not", self._ms(meta))

    @v_args(meta=True)
    def goal_named(self, meta: Any, items: list[Any]) -> ast.ALiteral:
        return ast.ALiteral(items[0], False, None, self._ms(meta))

    def entity(self, items: list[Token]) -> tuple[str, str, Span]:
        return (str(items[0]), str(items[1]), self._ts(items[0]))

    def entities(self, items: list[Any]) -> tuple[str, Any]:
        return ("entities", items)

    def facts(self, items: list[Any]) -> tuple[str, Any]:
        return ("facts", items)

    def english_facts(self, items: list[Token]) -> tuple[str, Any]:
        return ("english", [ast.AString(str(items[0])[1:-1], self._ts(items[0]))])

    def expect(self, items: list[Any]) -> tuple[str, Any]:
        by = tuple((str(t), self._ts(t)) for t in items[1:])
        return ("goals", [AGoal(items[0], by, True)])

    def reject(self, items: list[Any]) -> tuple[str, Any]:
        return ("goals", [AGoal(items[0], (), False)])

    @v_args(meta=True)
    def case(self, meta: Any, items: list[Any]) -> ACase:
        cid, title, *fields = items
        groups: dict[str, list[Any]] = {"entities": [], "facts": [], "english": [], "goals": []}
        for key, values in fields:
            groups[key].extend(values)
        return ACase(str(cid), str(title)[1:-1], tuple(groups["entities"]),
                     tuple(groups["facts"]), tuple(groups["english"]), tuple(groups["goals"]),
                     self._ms(meta))

    def file(self, items: list[ACase]) -> tuple[ACase, ...]:
        return tuple(items)


def parse_cases(src: Source) -> tuple[ACase, ...]:
    """Parse a whole .tests file."""
    check_depth(src)
    try:
        tree = _parser().parse(src.text)
    except UnexpectedInput as exc:
        raise GolscError(parse_error(exc, src, 0, "test file")) from None
    return _ToCases(src).transform(tree)
