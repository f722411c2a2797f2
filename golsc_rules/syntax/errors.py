"""Turn Lark's parse errors into located diagnostics that say what was expected."""

from __future__ import annotations

import difflib

from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from golsc_rules.errors import Diagnostic, error
from golsc_rules.syntax.source import Source

_NAMES = {
    "LPAR": "'('", "RPAR": "')'", "COMMA": "','", "_DOT": "'.'", "DOT": "'.'",
    "STRING": "a quoted string", "NAME": "a variable or entity name", "PRED": "a predicate name",
    "RULE_ID": "a rule id like RW-008", "ARROW": "'->'", "AND": "'&'", "OR": "'|'", "NOT": "'~'",
    "IFF": "'<->'", "QUANT": "'forall' or 'exists'", "MODAL": "'must', 'may' or 'should'",
    "UNLESS": "'unless'", "SORT": "a sort name", "VAR": "a variable", "KIND": "'observable' or 'action'",
    "PFIELD": "'reads', 'means' or 'threshold'", "$END": "the end of the input", "_GT": "'>'",
}
_ENGLISH_NAMES = {**_NAMES, "AND": "'and'", "OR": "'or'", "NOT": "'not'"}


def describe_expected(names: set[str] | frozenset[str], english: bool = False) -> str:
    """A readable list of expected terminals."""
    table = _ENGLISH_NAMES if english else _NAMES
    shown = sorted({table.get(n, _keyword(n)) for n in names})
    if len(shown) > 8:
        shown = shown[:8] + ["..."]
    return ", ".join(shown)


def _keyword(name: str) -> str:
    if name.startswith("__ANON") or name.isupper():
        return name.lower().replace("_", " ").strip() if not name.startswith("__ANON") else "a word"
    return name


def parse_error(exc: UnexpectedInput, src: Source, base: int = 0, what: str = "input",
                stop: int | None = None) -> Diagnostic:
    """One E100/E106 diagnostic for a Lark error at offset `base` within `src`."""
    pos = base + (exc.pos_in_stream or 0)
    eng = what.startswith("English")
    if isinstance(exc, UnexpectedCharacters):
        ch = src.text[pos] if pos < len(src.text) else ""
        if ch == '"':
            return error("E106", "unterminated string: no closing '\"'", src.span(pos, pos + 1),
                         "close the string with '\"'; strings cannot contain '\"' or '\\'")
        return error("E100", f"syntax error in {what}: unexpected character {ch!r}",
                     src.span(pos, pos + 1),
                     f"expected {describe_expected(exc.allowed or set(), eng)}")
    end = len(src.text) if stop is None else stop
    if isinstance(exc, UnexpectedEOF):
        return error("E100", f"syntax error in {what}: unexpected end of input", src.span(end, end),
                     f"expected {describe_expected(set(exc.expected), eng)}")
    if isinstance(exc, UnexpectedToken):
        tok = exc.token
        start = base + (tok.start_pos or 0)
        if tok.type == "$END":
            return error("E100", f"syntax error in {what}: unexpected end of input",
                         src.span(end, end),
                         f"expected {describe_expected(exc.accepts or exc.expected, eng)}")
        expected = exc.accepts or exc.expected
        words = [n.lower() for n in expected if n.isupper() and not n.startswith("_")]
        near = difflib.get_close_matches(str(tok).lower(), words, n=1, cutoff=0.75)
        hint = f"did you mean {near[0]!r}? " if near else ""
        return error("E100", f"syntax error in {what}: unexpected {str(tok)!r}",
                     src.span(start, start + len(str(tok))),
                     f"{hint}expected {describe_expected(expected, eng)}")
    return error("E100", f"syntax error in {what}", src.span(pos, pos), "check the syntax")
