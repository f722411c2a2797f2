"""IR -> structured English, through the vocabulary's templates (parses back to the same IR)."""

from __future__ import annotations

from golsc_rules.ir import formula as F
from golsc_rules.ir.rules import RuleLogic
from golsc_rules.ir.vocabulary import Vocabulary, article


def literal_text(vocab: Vocabulary, f: F.Atom | F.Modal, intro: str | None = None) -> str:
    """One atom or modal atom; `intro` replaces the first argument by `a <noun> x`."""
    atom = f.atom if isinstance(f, F.Modal) else f
    pred = vocab.predicates[atom.pred]
    args = list(atom.args)
    if intro is not None:
        args[0] = intro
    modal = f.modality.words if isinstance(f, F.Modal) else None
    return pred.template.render(tuple(args), modal)


def _intro(vocab: Vocabulary, sort_atom: F.Formula, nxt: F.Formula) -> str | None:
    """`a pedestrian y` when a sort atom S(y) is followed by a literal whose subject is y."""
    if not isinstance(sort_atom, F.Atom) or not isinstance(nxt, (F.Atom, F.Modal)):
        return None
    pred = vocab.predicates[sort_atom.pred]
    target = nxt.atom if isinstance(nxt, F.Modal) else nxt
    tpl = vocab.predicates[target.pred].template
    if pred.sort_of is None or tpl.parts[0] != 0 or target.args[0] != sort_atom.args[0]:
        return None
    noun = vocab.sorts[pred.sort_of].noun
    return f"{article(noun)} {noun} {sort_atom.args[0]}"


def condition_text(vocab: Vocabulary, f: F.Formula) -> str:
    """A condition: literals joined by `and`/`or`, parentheses for an `or` inside an `and`."""
    if isinstance(f, (F.Atom, F.Modal)):
        return literal_text(vocab, f)
    if isinstance(f, F.Not):
        return "it is not the case that " + condition_text(vocab, f.arg)
    if isinstance(f, F.And):
        return " and ".join(_conj_items(vocab, f.args))
    if isinstance(f, F.Or):
        return " or ".join(condition_text(vocab, a) for a in f.args)
    if isinstance(f, F.Exists):
        return f"there is some {f.var} such that ({condition_text(vocab, f.body)})"
    if isinstance(f, F.Implies):
        return f"(if {condition_text(vocab, f.left)} then {condition_text(vocab, f.right)})"
    if isinstance(f, F.Iff):
        return f"({condition_text(vocab, f.left)} if and only if {condition_text(vocab, f.right)})"
    raise TypeError(f"not a formula: {f!r}")


def _conj_items(vocab: Vocabulary, args: tuple[F.Formula, ...]) -> list[str]:
    out: list[str] = []
    i = 0
    while i < len(args):
        a = args[i]
        intro = _intro(vocab, a, args[i + 1]) if i + 1 < len(args) else None
        if intro is not None:
            out.append(literal_text(vocab, args[i + 1], intro))  # type: ignore[arg-type]
            i += 2
            continue
        text = condition_text(vocab, a)
        out.append(f"({text})" if isinstance(a, F.Or) else text)
        i += 1
    return out


def rule_sentence(vocab: Vocabulary, logic: RuleLogic) -> str:
    """The whole rule as one English sentence."""
    heads = " and ".join(literal_text(vocab, h) for h in logic.heads)
    text = f"If {condition_text(vocab, logic.body)}, then {heads}"
    if logic.unless is not None:
        text += f", unless {condition_text(vocab, logic.unless)}"
    return text + "."


def fact_sentence(vocab: Vocabulary, f: F.Atom | F.Not) -> str:
    return condition_text(vocab, f) + "."
