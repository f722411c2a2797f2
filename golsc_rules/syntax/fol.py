"""The FOL front end: rule files, rule formulas and ground literals -> AST with spans."""

from __future__ import annotations

import re
from functools import lru_cache
from typing import Any

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedInput, VisitError

from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.resources import grammar_path
from golsc_rules.syntax import ast
from golsc_rules.syntax.errors import parse_error
from golsc_rules.syntax.source import Source, check_depth

MODALITY_WORDS = {"must": "must", "may": "may", "should": "should"}


@lru_cache(maxsize=1)
def _parser() -> Lark:
    text = grammar_path("rules.lark").read_text(encoding="utf-8")
    return Lark(text, parser="lalr", lexer="contextual", propagate_positions=True, cache=True,
                start=["file", "rule_formula", "literal_list"], maybe_placeholders=False)


class _ToAst(Transformer[Token, Any]):
    """Lark tree -> AST; every node gets a span in the source file."""

    def __init__(self, src: Source, base: int = 0) -> None:
        super().__init__()
        self.src = src
        self.base = base

    def _span(self, start: int, end: int) -> Span:
        return self.src.span(self.base + start, self.base + end)

    def _meta_span(self, meta: Any) -> Span:
        if getattr(meta, "empty", True):
            return self._span(0, 0)
        return self._span(meta.start_pos, meta.end_pos)

    def _tok_span(self, tok: Token) -> Span:
        return self._span(tok.start_pos or 0, tok.end_pos or 0)

    def _string(self, tok: Token) -> ast.AString:
        return ast.AString(str(tok)[1:-1], self._tok_span(tok))

    # ---- formulas -----------------------------------------------------------------------
    @v_args(meta=True)
    def arg_list(self, meta: Any, items: list[Token]) -> tuple[ast.Name, ...]:
        return tuple(ast.Name(str(t), self._tok_span(t)) for t in items)

    var_list = arg_list

    @v_args(meta=True)
    def atom(self, meta: Any, items: list[Any]) -> ast.AAtom:
        name, args = items
        return ast.AAtom(str(name), args, self._meta_span(meta), self._tok_span(name))

    @v_args(meta=True)
    def modal_atom(self, meta: Any, items: list[Any]) -> ast.AModal:
        return ast.AModal(MODALITY_WORDS[str(items[0])], items[1], self._meta_span(meta))

    @v_args(meta=True)
    def modal_not_atom(self, meta: Any, items: list[Any]) -> ast.AModal:
        if str(items[0]) != "must":
            raise GolscError(error("E100", f"'{items[0]} not' is not a modality",
                                   self._tok_span(items[0]),
                                   "the modalities are must, must not, may and should"))
        return ast.AModal("must_not", items[2], self._meta_span(meta))

    @v_args(meta=True)
    def negation(self, meta: Any, items: list[Any]) -> ast.ANot:
        return ast.ANot(items[1], self._meta_span(meta))

    @v_args(meta=True)
    def conj(self, meta: Any, items: list[Any]) -> ast.AAnd:
        return ast.AAnd(tuple(items[::2]), self._meta_span(meta))

    @v_args(meta=True)
    def disj(self, meta: Any, items: list[Any]) -> ast.AOr:
        return ast.AOr(tuple(items[::2]), self._meta_span(meta))

    @v_args(meta=True)
    def implies(self, meta: Any, items: list[Any]) -> ast.AImplies:
        return ast.AImplies(items[0], items[2], self._meta_span(meta))

    @v_args(meta=True)
    def iff(self, meta: Any, items: list[Any]) -> ast.AIff:
        return ast.AIff(items[0], items[2], self._meta_span(meta))

    @v_args(meta=True)
    def quantified(self, meta: Any, items: list[Any]) -> ast.AQuant:
        word = str(items[0])
        kind = "forall" if word in ("forall", "∀") else "exists"
        return ast.AQuant(kind, items[1], items[2], self._meta_span(meta))

    @v_args(meta=True)
    def rule_formula(self, meta: Any, items: list[Any]) -> ast.ARuleFormula:
        unless = items[2] if len(items) == 3 else None
        return ast.ARuleFormula(items[0], unless, self._meta_span(meta))

    # ---- literals -----------------------------------------------------------------------
    @v_args(meta=True)
    def literal(self, meta: Any, items: list[Any]) -> ast.ALiteral:
        if len(items) == 2 and isinstance(items[0], Token) and items[0].type == "MODAL":
            return ast.ALiteral(items[1], False, MODALITY_WORDS[str(items[0])], self._meta_span(meta))
        return ast.ALiteral(items[-1], len(items) == 2, None, self._meta_span(meta))

    @v_args(meta=True)
    def modal_not_literal(self, meta: Any, items: list[Any]) -> ast.ALiteral:
        return ast.ALiteral(items[2], False, "must_not", self._meta_span(meta))

    def literal_list(self, items: list[ast.ALiteral]) -> tuple[ast.ALiteral, ...]:
        return tuple(items)

    # ---- rule files ---------------------------------------------------------------------
    def handbook(self, items: list[Token]) -> tuple[str, Any]:
        return ("handbook", self._string(items[0]))

    def statute(self, items: list[Token]) -> tuple[str, Any]:
        return ("statute", self._string(items[0]))

    def source(self, items: list[Token]) -> tuple[str, Any]:
        return ("source", self._string(items[0]))

    def note(self, items: list[Token]) -> tuple[str, Any]:
        return ("note", self._string(items[0]))

    def english(self, items: list[Token]) -> tuple[str, Any]:
        return ("english", self._string(items[0]))

    def fol(self, items: list[Any]) -> tuple[str, Any]:
        return ("fol", items[0])

    @v_args(meta=True)
    def rule(self, meta: Any, items: list[Any]) -> ast.ARule:
        rid, title, *fields = items
        groups: dict[str, list[Any]] = {k: [] for k in
                                        ("handbook", "statute", "source", "note", "fol", "english")}
        for key, value in fields:
            groups[key].append(value)
        fol_text = tuple(self.src.text[f.span.start:f.span.end] for f in groups["fol"])
        return ast.ARule(
            str(rid), self._tok_span(rid), self._string(title), tuple(groups["handbook"]),
            tuple(groups["statute"]), tuple(groups["source"]), tuple(groups["note"]),
            tuple(groups["fol"]), tuple(groups["english"]), self._meta_span(meta), fol_text,
            tuple(k for k, _ in fields))

    def priority_group(self, items: list[Token]) -> tuple[tuple[str, Span], ...]:
        return tuple((str(t), self._tok_span(t)) for t in items)

    @v_args(meta=True)
    def priority(self, meta: Any, items: list[Any]) -> ast.APriority:
        groups = tuple(i for i in items if isinstance(i, tuple))
        note = next((self._string(t) for t in items if isinstance(t, Token)), None)
        return ast.APriority(groups, note, self._meta_span(meta))

    def file(self, items: list[ast.ARule | ast.APriority]
             ) -> tuple[tuple[ast.ARule, ...], tuple[ast.APriority, ...]]:
        return (tuple(i for i in items if isinstance(i, ast.ARule)),
                tuple(i for i in items if isinstance(i, ast.APriority)))


def _run(src: Source, text: str, start: str, base: int, what: str,
         comments: list[Token] | None = None) -> Any:
    try:
        tree = _parser().parse(text, start=start)
    except UnexpectedInput as exc:
        raise GolscError(parse_error(exc, src, base, what, base + len(text))) from None
    try:
        return _ToAst(src, base).transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, GolscError):
            raise exc.orig_exc from None
        raise
    except RecursionError:
        raise GolscError(error("E104", f"{what} is nested too deeply", src.span(base, base),
                               "flatten the formula")) from None


def parse_rules_file(src: Source) -> ast.AFile:
    """Parse a whole .rules file."""
    check_depth(src)
    rules, priorities = _run(src, src.text, "file", 0, "rule file")
    return ast.AFile(src.path, rules, tuple(collect_comments(src)), priorities)


# A block starts with `rule` or `priority` at the start of a line (strings never do in practice).
_BLOCK_START = re.compile(r"^[ \t]*(?:rule|priority)\b", re.MULTILINE)


def parse_rules_file_recovering(src: Source) -> tuple[ast.AFile, list[Diagnostic]]:
    """Parse a .rules file, recovering from syntax errors at the next `rule` or `priority`
    block, so the blocks after an error are still parsed and checked. The first diagnostic
    is the one `parse_rules_file` raises; the AFile holds every block that parsed."""
    check_depth(src)
    starts = [m.start() for m in _BLOCK_START.finditer(src.text)]
    rules: list[ast.ARule] = []
    priorities: list[ast.APriority] = []
    diags: list[Diagnostic] = []
    pos: int | None = 0
    while pos is not None:
        pos = _parse_from(src, pos, starts, rules, priorities, diags)
    return ast.AFile(src.path, tuple(rules), tuple(collect_comments(src)),
                     tuple(priorities)), diags


def _parse_from(src: Source, pos: int, starts: list[int], rules: list[ast.ARule],
                priorities: list[ast.APriority], diags: list[Diagnostic]) -> int | None:
    """Parse src.text[pos:] into `rules` and `priorities`; on an error, keep the blocks before
    the broken one and return where to resume (None when done)."""
    try:
        found = _run(src, src.text[pos:], "file", pos, "rule file")
    except GolscError as exc:
        diags.extend(exc.diagnostics)
        span = exc.diagnostics[0].span if exc.diagnostics else None
        at = span.start if span is not None else len(src.text)
        # an error on a block's first word means the block before it is unfinished
        broken = max((s for s in starts if pos <= s < at), default=pos)
        if broken > pos:
            try:  # the blocks before the broken one parse on their own
                _keep(_run(src, src.text[pos:broken], "file", pos, "rule file"),
                      rules, priorities)
            except GolscError:
                pass
        return next((s for s in starts if s >= at and s > pos), None)
    _keep(found, rules, priorities)
    return None


def _keep(found: tuple[tuple[ast.ARule, ...], tuple[ast.APriority, ...]],
          rules: list[ast.ARule], priorities: list[ast.APriority]) -> None:
    rules.extend(found[0])
    priorities.extend(found[1])


def collect_comments(src: Source) -> list[ast.Comment]:
    """`#` comments outside strings, in order (the formatter keeps every one)."""
    out: list[ast.Comment] = []
    i, text, n = 0, src.text, len(src.text)
    while i < n:
        ch = text[i]
        if ch == '"':
            j = text.find('"', i + 1)
            i = n if j < 0 else j + 1
        elif ch == "#":
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(ast.Comment(text[i:j].rstrip(), src.span(i, j)))
            i = j
        else:
            i += 1
    return out


def parse_rule_formula(src: Source, start: int = 0, end: int | None = None) -> ast.ARuleFormula:
    """Parse one rule formula, e.g. given on the command line."""
    check_depth(src, start, end)
    text = src.text[start:end]
    return _run(src, text, "rule_formula", start, "formula")


def parse_literals(src: Source, start: int = 0, end: int | None = None) -> tuple[ast.ALiteral, ...]:
    """Parse comma-separated ground literals: `Pedestrian(p1), ~CanSee(v1, p1)`."""
    check_depth(src, start, end)  # only the part parsed: a scene's facts one by one
    text = src.text[start:end]
    return _run(src, text, "literal_list", start, "literal")
