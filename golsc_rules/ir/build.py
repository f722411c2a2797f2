"""AST -> IR: check a rule's names, arity, sorts, variables and shape through the vocabulary."""

from __future__ import annotations

from dataclasses import dataclass, field

from golsc_rules.errors import Diagnostic, GolscError, Span, error, warning
from golsc_rules.ir import formula as F
from golsc_rules.ir.formula import Modality
from golsc_rules.ir.rules import RuleLogic
from golsc_rules.ir.sorts import infer_sorts
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.syntax import ast

MAX_VARIABLES = 2


@dataclass
class _Scope:
    """What one rule's conversion has seen: bound names, sort requirements, diagnostics."""

    vocab: Vocabulary
    universal: dict[str, Span] = field(default_factory=dict)
    bound: list[str] = field(default_factory=list)
    used: dict[str, Span] = field(default_factory=dict)
    diags: list[Diagnostic] = field(default_factory=list)
    implicit: bool = False
    all_names: dict[str, Span] = field(default_factory=dict)


def build_rule_logic(rf: ast.ARuleFormula, vocab: Vocabulary
                     ) -> tuple[RuleLogic | None, tuple[tuple[str, str], ...], list[Diagnostic]]:
    """Convert one rule formula; returns the logic (None on errors), variable sorts, diagnostics."""
    scope = _Scope(vocab, implicit=rf.implicit_forall)
    formula = rf.formula
    while isinstance(formula, ast.AQuant) and formula.kind == "forall":
        for n in formula.names:
            _declare(scope, n, universal=True)
        formula = formula.body
    if not isinstance(formula, ast.AImplies):
        scope.diags.append(error(
            "R410", "a rule must be an implication: BODY -> HEAD", formula.span,
            "write `forall x, y. CONDITIONS -> must ACTION(x, y)`"))
        return None, (), scope.diags
    body = _convert(scope, formula.left, in_head=False)
    heads = _heads(scope, formula.right)
    unless = _convert(scope, rf.unless, in_head=False) if rf.unless is not None else None
    if body is None or heads is None:
        return None, (), scope.diags
    _check_variables(scope, body, heads, unless)
    order = [v for v in free_variables(body) if v in scope.universal]
    for h in heads:
        order.extend(a for a in h.atom.args if a not in order)
    order.extend(v for v in scope.universal if v not in order)
    logic = RuleLogic(tuple(dict.fromkeys(order)), body, tuple(heads), unless)
    sorts, sort_diags = infer_sorts(logic, scope.vocab)
    scope.diags.extend(sort_diags)
    if any(d.severity == "error" for d in scope.diags):
        return None, (), scope.diags
    return logic, tuple((v, sorts[v][0]) for v in logic.variables if v in sorts), scope.diags


def _free_span(f: F.Formula, var: str) -> Span | None:
    """The span of the first atom where `var` occurs free."""
    stack: list[tuple[F.Formula, frozenset[str]]] = [(f, frozenset())]
    while stack:
        node, bound = stack.pop()
        if isinstance(node, F.Atom) and var in node.args and var not in bound:
            return node.span
        if isinstance(node, F.Exists):
            stack.append((node.body, bound | {node.var}))
        else:
            stack.extend((c, bound) for c in reversed(F.children(node)))
    return None


def free_variables(f: F.Formula) -> list[str]:
    """Variables not bound by an `exists` around them, in order of first occurrence."""
    out: dict[str, None] = {}
    stack: list[tuple[F.Formula, frozenset[str]]] = [(f, frozenset())]
    while stack:
        node, bound = stack.pop()
        if isinstance(node, F.Atom):
            out.update((a, None) for a in node.args if a not in bound)
        elif isinstance(node, F.Exists):
            stack.append((node.body, bound | {node.var}))
        else:
            stack.extend((c, bound) for c in reversed(F.children(node)))
    return list(out)


def _declare(scope: _Scope, n: ast.Name, universal: bool) -> None:
    # An inner `exists y` may reuse an outer name (the two-variable idiom); the prefix may not.
    if universal and n.text in scope.universal:
        scope.diags.append(error("Q305", f"variable '{n.text}' is quantified twice", n.span,
                                 "give the inner variable another name"))
    if universal:
        scope.universal[n.text] = n.span
    scope.all_names.setdefault(n.text, n.span)


def _use(scope: _Scope, n: ast.Name) -> None:
    if n.text not in scope.universal and n.text not in scope.bound:
        if scope.implicit:
            scope.universal[n.text] = n.span
        else:
            scope.diags.append(error(
                "Q301", f"'{n.text}' is not quantified: rules have no constants or free variables",
                n.span, f"add it to the prefix: forall ..., {n.text}."))
            scope.universal[n.text] = n.span  # report once
    scope.used.setdefault(n.text, n.span)
    scope.all_names.setdefault(n.text, n.span)


def _atom(scope: _Scope, a: ast.AAtom) -> F.Atom | F.Modal:
    vocab = scope.vocab
    split = vocab.split_modal_name(a.name) if a.name not in vocab.predicates else None
    if split is not None:
        inner = ast.AAtom(split[1], a.args, a.span, a.name_span)
        return vocab.modal(split[0], _plain_atom(scope, inner), a.span)
    return _plain_atom(scope, a)


def _modal(scope: _Scope, modality: Modality, atom: F.Atom, span: Span, in_head: bool
           ) -> F.Modal:
    if not scope.vocab.predicates[atom.pred].observable:
        return F.Modal(modality, atom, span)
    what = "rules cannot conclude it" if in_head else "it takes no modality"
    raise GolscError(error("V204", f"'{atom.pred}' is observable: {what}", span,
                           "conclude an action predicate; observables come from perception"
                           if in_head else f"write {atom.pred}(...) without a modality"))


def _plain_atom(scope: _Scope, a: ast.AAtom) -> F.Atom:
    for n in a.args:
        _use(scope, n)
    atom = scope.vocab.atom(a.name, tuple(n.text for n in a.args), a.name_span or a.span)
    return F.Atom(atom.pred, atom.args, a.span)


def _convert(scope: _Scope, node: ast.AFormula, in_head: bool) -> F.Formula | None:
    try:
        return _conv(scope, node)
    except GolscError as exc:
        scope.diags.extend(exc.diagnostics)
        return None


def _conv(scope: _Scope, node: ast.AFormula) -> F.Formula:
    if isinstance(node, (ast.AAnd, ast.AOr)):
        parts = [_convert(scope, a, in_head=False) for a in node.args]
        if any(p is None for p in parts):
            raise GolscError([])  # already reported
        return _flat(F.And if isinstance(node, ast.AAnd) else F.Or, parts, node.span)  # type: ignore[arg-type]
    if isinstance(node, ast.AAtom):
        return _atom(scope, node)
    if isinstance(node, ast.AModal):
        inner = _plain_atom(scope, node.atom)
        return _modal(scope, Modality(node.modality), inner, node.span, in_head=False)
    if isinstance(node, ast.ANot):
        arg = _conv(scope, node.arg)
        if not isinstance(arg, F.Atom) or not scope.vocab.predicates[arg.pred].observable:
            raise GolscError(error(
                "V208", "only observable atoms can be negated in a rule", node.span,
                "state an exception with `unless` instead"))
        return F.Not(arg, node.span)
    if isinstance(node, ast.AImplies):
        left = _observable_only(_conv(scope, node.left), "the premise of '->'")
        return F.Implies(left, _conv(scope, node.right), node.span)
    if isinstance(node, ast.AIff):
        left = _observable_only(_conv(scope, node.left), "a side of '<->'")
        right = _observable_only(_conv(scope, node.right), "a side of '<->'")
        return F.Iff(left, right, node.span)
    return _quant(scope, node)


def _observable_only(f: F.Formula, where: str) -> F.Formula:
    """A subformula that is read negated (NNF) may not mention conclusions."""
    modal = next((n for n in F.walk(f) if isinstance(n, F.Modal)), None)
    if modal is not None:
        raise GolscError(error(
            "V208", f"{where} is read negated, and only observable atoms can be negated",
            modal.span, "state the condition on the conclusion with `unless` instead"))
    return f


def _quant(scope: _Scope, node: ast.AQuant) -> F.Formula:
    if node.kind == "forall":
        raise GolscError(error("R410", "`forall` may only begin a rule", node.span,
                               "move the variables into the rule's prefix"))
    for n in node.names:
        _declare(scope, n, universal=False)
        scope.bound.append(n.text)
    try:
        body = _conv(scope, node.body)
    finally:
        for _ in node.names:
            scope.bound.pop()
    for n in reversed(node.names):
        body = F.Exists(n.text, body, node.span)
    return body


def _flat(kind: type, args: list[F.Formula], span: Span) -> F.Formula:
    flat: list[F.Formula] = []
    for a in args:
        flat.extend(a.args if isinstance(a, kind) else (a,))  # type: ignore[union-attr, arg-type]
    return flat[0] if len(flat) == 1 else kind(tuple(flat), span)


def _heads(scope: _Scope, node: ast.AFormula) -> list[F.Modal] | None:
    parts = list(node.args) if isinstance(node, ast.AAnd) else [node]
    out: list[F.Modal] = []
    for part in parts:
        try:
            out.append(_head(scope, part))
        except GolscError as exc:
            scope.diags.extend(exc.diagnostics)
    return out if len(out) == len(parts) else None


def _head(scope: _Scope, node: ast.AFormula) -> F.Modal:
    if isinstance(node, ast.AModal):
        inner = _plain_atom(scope, node.atom)
        return scope.vocab.modal(Modality(node.modality), inner, node.span)
    if isinstance(node, ast.AAtom):
        converted = _atom(scope, node)
        if isinstance(converted, F.Modal):
            return converted
        pred = scope.vocab.predicates[converted.pred]
        if pred.observable:
            raise GolscError(error(
                "V204", f"'{pred.name}' is observable: rules cannot conclude it", node.span,
                "conclude an action predicate under a modality, e.g. `must Yield(x, y)`"))
        raise GolscError(error("V207", f"the conclusion '{pred.name}' has no modality", node.span,
                               f"write `must {pred.name}(...)`, `must not`, `may` or `should`"))
    raise GolscError(error("R410", "the conclusion must be modal atoms joined by '&'", node.span,
                           "move disjunctions and negations into the body or an exception"))


def _check_variables(scope: _Scope, body: F.Formula, heads: list[F.Modal],
                     unless: F.Formula | None) -> None:
    body_free = set(free_variables(body))
    seen = body_free | {a for h in heads for a in h.atom.args}
    if unless is not None:
        seen |= set(free_variables(unless))
    for name, span in scope.universal.items():
        if name not in seen and not scope.implicit:
            scope.diags.append(warning("Q303", f"variable '{name}' is quantified but never used",
                                       span, "remove it from the prefix"))
    for h in heads:
        for name in dict.fromkeys(a for a in h.atom.args if a not in body_free):
            scope.diags.append(error(
                "Q302", f"'{name}' occurs in the conclusion but not in the "
                f"{'condition' if scope.implicit else 'body'}", h.span,
                "every conclusion variable must be bound by a condition"))
    if unless is not None:
        for name in (v for v in free_variables(unless) if v not in body_free):
            where = "body" if not scope.implicit else "condition"
            fix = (f"bind it inside the exception: unless exists {name}. ..." if not scope.implicit
                   else f"write 'there is some {name} such that (...)'")
            scope.diags.append(error(
                "Q306", f"'{name}' occurs in the exception but not in the {where}",
                _free_span(unless, name) or unless.span, fix))
    names = list(scope.all_names)
    if len(names) > MAX_VARIABLES:
        third = names[MAX_VARIABLES]
        scope.diags.append(error(
            "Q304", f"the rule uses {len(names)} variables ({', '.join(names)}); at most "
            f"{MAX_VARIABLES} are allowed", scope.all_names[third],
            "fold the third participant into a predicate, e.g. AtAllWayStop(x) or PathsCross(x, y)"))
