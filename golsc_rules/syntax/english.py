"""The structured-English front end: a Lark grammar generated from the vocabulary's templates.

Rule sentences (`If ..., then ..., unless ....`) and fact sentences (`p1 is a pedestrian.`)
parse into the same AST as the FOL front end, with spans in the enclosing file.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import GrammarError, UnexpectedInput, VisitError

from golsc_rules.errors import GolscError, Span, error
from golsc_rules.ir.vocabulary import Predicate, Vocabulary
from golsc_rules.syntax import ast
from golsc_rules.syntax.errors import parse_error
from golsc_rules.syntax.source import Source, check_depth

_FIXED = r'''
rule_sentence: "if" cond "," "then" heads unless? "."
unless: "," "unless" cond
fact_text: (fact ".")*
fact: literal

cond: conj ("or" conj)*
conj: item ("and" item)*
?item: literal
     | "(" cond ")"
     | "(" "if" cond "then" cond ")"                         -> implies_item
     | "(" cond "if" "and" "only" "if" cond ")"              -> iff_item
     | "there" "is" "some" NAME "such" "that" "(" cond ")"  -> exists_item
?literal: pos
        | "it" "is" "not" "the" "case" "that" pos         -> neg_literal
heads: head ("and" head)*
modal: "must"          -> must
     | "must" "not"    -> must_not
     | "may"           -> may
     | "should"        -> should
subj: NAME
    | _article noun NAME  -> intro
sort_phrase: subj "is" _article noun
_article: "a" | "an"
NAME: /[a-z_][A-Za-z0-9_]*/
%import common.WS
%ignore WS
'''


def _q(word: str) -> str:
    return '"' + word + '"'


@dataclass(frozen=True)
class EnglishGrammar:
    """The generated grammar text, its parser, and what each generated rule stands for."""

    text: str
    parser: Lark
    rule_preds: dict[str, tuple[str, bool]]  # rule name -> (predicate, is_modal)
    noun_sorts: dict[str, str]  # noun rule -> sort


def grammar_text(vocab: Vocabulary) -> tuple[str, dict[str, tuple[str, bool]], dict[str, str]]:
    """Generate the Lark grammar for a vocabulary's templates."""
    lines = [_FIXED]
    rule_preds: dict[str, tuple[str, bool]] = {}
    noun_sorts: dict[str, str] = {}
    noun_alts = []
    for i, sort in enumerate(vocab.sorts.values()):
        name = f"n_{i}"
        noun_sorts[name] = sort.name
        noun_alts.append(" ".join(_q(w) for w in sort.noun.split()) + f" -> {name}")
    lines.append("noun: " + "\n    | ".join(noun_alts))
    pos_alts: list[str] = ["sort_phrase"]
    head_alts: list[str] = []
    for i, pred in enumerate(p for p in vocab.predicates.values() if p.sort_of is None):
        name = f"p_{i}"
        rule_preds[name] = (pred.name, pred.kind == "action")
        lines.append(f"{name}: {_template_rule(pred)}")
        (head_alts if pred.kind == "action" else pos_alts).append(name)
    lines.append("?pos: " + "\n    | ".join(pos_alts + head_alts))
    lines.append("?head: " + ("\n    | ".join(head_alts) if head_alts else '"never"'))
    return "\n".join(lines), rule_preds, noun_sorts


def _template_rule(pred: Predicate) -> str:
    parts = []
    for i, part in enumerate(pred.template.parts):
        if isinstance(part, int):
            parts.append("subj" if i == 0 else "NAME")
        else:
            parts.append(_q(part))
        if i == 0 and pred.kind == "action":
            parts.append("modal")
    return " ".join(parts)


def build_english(vocab: Vocabulary) -> EnglishGrammar:
    """Build the English parser for a vocabulary; an ambiguous template set is an error."""
    text, rule_preds, noun_sorts = grammar_text(vocab)
    try:
        parser = Lark(text, parser="lalr", lexer="contextual", propagate_positions=True, cache=True,
                      start=["rule_sentence", "fact_text"], maybe_placeholders=False, strict=True)
    except GrammarError as exc:
        raise GolscError(error("V218", "the vocabulary's English templates are ambiguous: "
                               + str(exc).splitlines()[0], None,
                               "make no template a prefix of another followed by 'and' or 'or', "
                               "and no two templates identical")) from None
    return EnglishGrammar(text, parser, rule_preds, noun_sorts)


class _ToAst(Transformer[Token, Any]):
    def __init__(self, g: EnglishGrammar, vocab: Vocabulary, src: Source, base: int) -> None:
        super().__init__()
        self.g, self.vocab, self.src, self.base = g, vocab, src, base

    def _span(self, start: int, end: int) -> Span:
        return self.src.span(self.base + start, self.base + end)

    def _ms(self, meta: Any) -> Span:
        return self._span(meta.start_pos, meta.end_pos) if not meta.empty else self._span(0, 0)

    def _name(self, tok: Token) -> ast.Name:
        return ast.Name(str(tok), self._span(tok.start_pos or 0, tok.end_pos or 0))

    def __default__(self, data: Any, children: list[Any], meta: Any) -> Any:
        key = str(data)
        if key in self.g.rule_preds:
            return self._pred(key, children, meta)
        if key in self.g.noun_sorts:
            return self.g.noun_sorts[key]
        return super().__default__(data, children, meta)

    def _pred(self, key: str, children: list[Any], meta: Any) -> Any:
        pred, is_modal = self.g.rule_preds[key]
        p = self.vocab.predicates[pred]
        modality = None
        names: list[ast.Name] = []
        intro: tuple[str, ast.Name, Span] | None = None
        for child in children:
            if isinstance(child, str) and child in ("must", "must_not", "may", "should"):
                modality = child
            elif isinstance(child, tuple):
                intro = child
                names.append(child[1])
            elif isinstance(child, ast.Name):
                names.append(child)
            elif isinstance(child, Token) and child.type == "NAME":
                names.append(self._name(child))
        slots = [part for part in p.template.parts if isinstance(part, int)]
        args: list[ast.Name | None] = [None] * p.arity
        for slot, name in zip(slots, names):
            args[slot] = name
        span = self._ms(meta)
        atom = ast.AAtom(pred, tuple(a for a in args if a is not None), span)
        node: ast.AFormula = ast.AModal(modality, atom, span) if is_modal and modality else atom
        if intro is None:
            return node
        sort, name, intro_span = intro
        sort_atom = ast.AAtom(self.vocab.sort_predicate(sort), (name,), intro_span)
        return ast.AAnd((sort_atom, node), span)

    def must(self, _: list[Any]) -> str:
        return "must"

    def must_not(self, _: list[Any]) -> str:
        return "must_not"

    def may(self, _: list[Any]) -> str:
        return "may"

    def should(self, _: list[Any]) -> str:
        return "should"

    def subj(self, items: list[Token]) -> ast.Name:
        return self._name(items[0])

    @v_args(meta=True)
    def intro(self, meta: Any, items: list[Any]) -> tuple[str, ast.Name, Span]:
        return (items[0], self._name(items[1]), self._ms(meta))

    @v_args(meta=True)
    def sort_phrase(self, meta: Any, items: list[Any]) -> ast.AAtom | ast.AAnd:
        subj, sort = items
        atom = ast.AAtom(self.vocab.sort_predicate(sort), (self._subject(subj),), self._ms(meta))
        if isinstance(subj, tuple):
            intro = ast.AAtom(self.vocab.sort_predicate(subj[0]), (subj[1],), subj[2])
            return ast.AAnd((intro, atom), self._ms(meta))
        return atom

    @staticmethod
    def _subject(subj: Any) -> ast.Name:
        return subj[1] if isinstance(subj, tuple) else subj

    @v_args(meta=True)
    def neg_literal(self, meta: Any, items: list[Any]) -> ast.ANot:
        return ast.ANot(items[0], self._ms(meta))

    @v_args(meta=True)
    def conj(self, meta: Any, items: list[Any]) -> ast.AFormula:
        flat: list[ast.AFormula] = []
        for it in items:
            flat.extend(it.args if isinstance(it, ast.AAnd) else (it,))
        return flat[0] if len(flat) == 1 else ast.AAnd(tuple(flat), self._ms(meta))

    @v_args(meta=True)
    def cond(self, meta: Any, items: list[Any]) -> ast.AFormula:
        return items[0] if len(items) == 1 else ast.AOr(tuple(items), self._ms(meta))

    @v_args(meta=True)
    def implies_item(self, meta: Any, items: list[Any]) -> ast.AImplies:
        return ast.AImplies(items[0], items[1], self._ms(meta))

    @v_args(meta=True)
    def iff_item(self, meta: Any, items: list[Any]) -> ast.AIff:
        return ast.AIff(items[0], items[1], self._ms(meta))

    @v_args(meta=True)
    def exists_item(self, meta: Any, items: list[Any]) -> ast.AQuant:
        return ast.AQuant("exists", (self._name(items[0]),), items[1], self._ms(meta))

    @v_args(meta=True)
    def heads(self, meta: Any, items: list[Any]) -> ast.AFormula:
        return items[0] if len(items) == 1 else ast.AAnd(tuple(items), self._ms(meta))

    def unless(self, items: list[Any]) -> Any:
        return items[0]

    @v_args(meta=True)
    def rule_sentence(self, meta: Any, items: list[Any]) -> ast.ARuleFormula:
        cond, heads = items[0], items[1]
        unless = items[2] if len(items) > 2 else None
        span = self._ms(meta)
        return ast.ARuleFormula(ast.AImplies(cond, heads, span), unless, span, implicit_forall=True)

    @v_args(meta=True)
    def fact(self, meta: Any, items: list[Any]) -> ast.AFormula:
        return items[0]

    def fact_text(self, items: list[Any]) -> tuple[Any, ...]:
        return tuple(items)


_SENTENCE_START = re.compile(r"(^|[.]\s+)([A-Z])")


def _lower_starts(text: str) -> str:
    """Sentences may begin with a capital; the grammar's words are lower case."""
    return _SENTENCE_START.sub(lambda m: m.group(1) + m.group(2).lower(), text)


def _parse(g: EnglishGrammar, vocab: Vocabulary, src: Source, start: int, end: int,
           what: str, entry: str) -> Any:
    check_depth(src, start, end, strings=False)
    text = _lower_starts(src.text[start:end])
    try:
        tree = g.parser.parse(text, start=entry)
    except UnexpectedInput as exc:
        raise GolscError(parse_error(exc, src, start, what, end)) from None
    try:
        return _ToAst(g, vocab, src, start).transform(tree)
    except VisitError as exc:
        if isinstance(exc.orig_exc, GolscError):
            raise exc.orig_exc from None
        raise
    except RecursionError:
        raise GolscError(error("E104", f"{what} is nested too deeply", src.span(start, start),
                               "split the sentence")) from None


def parse_english_rule(g: EnglishGrammar, vocab: Vocabulary, src: Source, start: int,
                       end: int) -> ast.ARuleFormula:
    """Parse one rule sentence found at [start, end) of `src`."""
    return _parse(g, vocab, src, start, end, "English rule", "rule_sentence")


def parse_english_facts(g: EnglishGrammar, vocab: Vocabulary, src: Source, start: int = 0,
                        end: int | None = None) -> tuple[Any, ...]:
    """Parse fact sentences: `p1 is a pedestrian. p1 is in the path of v1.`"""
    stop = len(src.text) if end is None else end
    return _parse(g, vocab, src, start, stop, "English facts", "fact_text")
