"""The vocabulary: sorts, predicates (observable or action), templates and integrity constraints.

IR atoms are built only through `Vocabulary`, which checks names, arity and sorts.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from pathlib import Path

from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.ir.formula import MODAL_PREFIXES, Atom, Modal, Modality
from golsc_rules.syntax.source import read_source
from golsc_rules.syntax.vocab import (
    CLit,
    DisjointDecl,
    ExclusiveDecl,
    NeverDecl,
    PredicateDecl,
    SortDecl,
    VLit,
    parse_vocab_file,
)

_WORD = re.compile(r"^[a-z0-9][a-z0-9'-]*$")
RESERVED_WORDS = frozenset({"if", "then", "unless", "must", "may", "should"})


@dataclass(frozen=True)
class Sort:
    name: str
    parent: str | None
    noun: str
    predicate: str
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Template:
    """An English template: words and 0-based argument slots, e.g. (0, 'is', 'in', ..., 1)."""

    parts: tuple[str | int, ...]

    def render(self, args: tuple[str, ...], modal: str | None = None) -> str:
        words: list[str] = []
        for i, part in enumerate(self.parts):
            words.append(args[part] if isinstance(part, int) else part)
            if modal is not None and i == 0:
                words.append(modal)
        return " ".join(words)


@dataclass(frozen=True)
class Predicate:
    name: str
    kind: str  # "observable" or "action"
    sorts: tuple[str, ...]
    template: Template
    meaning: str
    threshold: str | None = None
    sort_of: str | None = None  # set for the predicate a sort declares
    span: Span | None = field(default=None, compare=False)

    @property
    def arity(self) -> int:
        return len(self.sorts)

    @property
    def observable(self) -> bool:
        return self.kind == "observable"


@dataclass(frozen=True)
class Pattern:
    """One side of an integrity constraint: an atom or a modal atom over variables."""

    modality: Modality | None
    pred: str
    args: tuple[str, ...]


@dataclass(frozen=True)
class Exclusion:
    """Two patterns that never hold together for the same values of their variables."""

    left: Pattern
    right: Pattern
    span: Span | None = field(default=None, compare=False)


@dataclass(frozen=True)
class NeverLit:
    """A literal of an integrity constraint: an observable pattern, reported true or (with
    `negated`) reported false."""

    negated: bool
    pattern: Pattern

    @property
    def name(self) -> str:
        """The scene atom's name: `P`, or `~P` for the reported-false twin."""
        return ("~" if self.negated else "") + self.pattern.pred

    def __str__(self) -> str:
        return f"{self.name}({', '.join(self.pattern.args)})"


@dataclass(frozen=True)
class Never:
    """Literals over at most two entities that no valid scene reports together
    (`never A(x) & ~B(x)`; `constraint A(x) -> B(x)` is `never A(x) & ~B(x)`)."""

    lits: tuple[NeverLit, ...]
    span: Span | None = field(default=None, compare=False)

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys(a for x in self.lits for a in x.pattern.args))

    def __str__(self) -> str:
        return "never " + " & ".join(str(x) for x in self.lits)


@dataclass(frozen=True)
class Vocabulary:
    sorts: dict[str, Sort]
    predicates: dict[str, Predicate]
    disjoint: frozenset[frozenset[str]]
    exclusions: tuple[Exclusion, ...]
    files: tuple[str, ...] = ()
    constraints: tuple[Never, ...] = ()  # the `never` and `constraint` declarations

    # ---- sorts --------------------------------------------------------------------------
    def ancestors(self, sort: str) -> list[str]:
        """The sort and its ancestors, nearest first."""
        out = []
        current: str | None = sort
        while current is not None and current not in out:
            out.append(current)
            current = self.sorts[current].parent if current in self.sorts else None
        return out

    def is_subsort(self, sub: str, sup: str) -> bool:
        return sup in self.ancestors(sub)

    def compatible(self, a: str, b: str) -> bool:
        """Can one entity have both sorts? False when some ancestors are declared disjoint."""
        return not any(frozenset((x, y)) in self.disjoint
                       for x in self.ancestors(a) for y in self.ancestors(b) if x != y)

    def meet(self, a: str, b: str) -> str:
        """The narrower of two compatible sorts (the first when neither is a subsort)."""
        return b if self.is_subsort(b, a) else a

    # ---- predicates ---------------------------------------------------------------------
    def get(self, name: str) -> Predicate | None:
        return self.predicates.get(name)

    def suggest(self, name: str, kind: str | None = None) -> str | None:
        """The declared name closest to a misspelt one; a misspelt modal name (`MustYeld`)
        gets a modal name (`MustYield`), but a modality on an observable (`MustStopped`) gets
        the observable."""
        if kind is None:
            for prefix, _ in MODAL_PREFIXES:
                rest = name[len(prefix):]
                if name.startswith(prefix) and rest and rest not in self.predicates:
                    action = self.suggest(rest, "action")
                    if action is not None:
                        return prefix + action
        names = [p.name for p in self.predicates.values() if kind is None or p.kind == kind]
        found = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
        if not found:
            lower = {n.lower(): n for n in names}
            found = difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.6)
            found = [lower[f] for f in found]
        return found[0] if found else None

    def split_modal_name(self, name: str) -> tuple[Modality, str] | None:
        """`MustNotOvertake` -> (must_not, 'Overtake') when Overtake is an action."""
        for prefix, modality in MODAL_PREFIXES:
            rest = name[len(prefix):]
            if name.startswith(prefix) and rest in self.predicates \
                    and self.predicates[rest].kind == "action":
                return modality, rest
        return None

    def atom(self, pred: str, args: tuple[str, ...], span: Span | None = None) -> Atom:
        """A checked atom: the predicate exists and the arity matches (sorts: see `check_sorts`)."""
        p = self.predicates.get(pred)
        if p is None:
            hint = self.suggest(pred)
            raise GolscError(error("V201", f"unknown predicate '{pred}'", span,
                                   f"did you mean '{hint}'?" if hint else
                                   "declare it in a .vocab file"))
        if len(args) != p.arity:
            raise GolscError(error("V202", f"'{pred}' takes {p.arity} argument"
                                   f"{'s' if p.arity != 1 else ''}, not {len(args)}", span,
                                   f"write {pred}({', '.join(_slot_names(p.arity))})"))
        return Atom(pred, tuple(args), span)

    def modal(self, modality: Modality, atom: Atom, span: Span | None = None) -> Modal:
        p = self.predicates[atom.pred]
        if p.kind != "action":
            raise GolscError(error(
                "V204", f"'{atom.pred}' is observable: rules cannot conclude it", span,
                "conclude an action predicate instead (observables come from perception)"))
        return Modal(modality, atom, span)

    def sort_predicate(self, sort: str) -> str:
        return self.sorts[sort].predicate


def _slot_names(n: int) -> list[str]:
    return ["x", "y"][:n] if n <= 2 else [f"x{i}" for i in range(n)]


def camel(sort: str) -> str:
    return "".join(part.capitalize() for part in sort.split("_"))


def article(noun: str) -> str:
    return "an" if noun[:1] in "aeiou" else "a"


# ---- building a vocabulary from files ---------------------------------------------------------
def parse_template(text: str, arity: int, kind: str, span: Span) -> Template:
    parts: list[str | int] = []
    for word in text.split():
        m = re.fullmatch(r"\{([0-9]+)\}", word)
        if m:
            parts.append(int(m.group(1)) - 1)
        elif not _WORD.match(word):
            raise GolscError(error("V212", f"template word {word!r} is not a lower-case word", span,
                                   "templates use lower-case words and {1}, {2} for arguments"))
        elif word in RESERVED_WORDS:
            raise GolscError(error("V212", f"template word {word!r} is reserved by the English "
                                   "rule syntax", span, "rephrase the template without it"))
        else:
            parts.append(word)
    slots = sorted(p for p in parts if isinstance(p, int))
    if slots != list(range(arity)):
        raise GolscError(error("V212", f"template must use each of {{1}}..{{{arity}}} exactly once",
                               span, "e.g. \"{1} is in the path of {2}\""))
    if kind == "action" and parts[0] != 0:
        raise GolscError(error("V212", "an action template must start with {1}", span,
                               "the modal word goes right after {1}: \"{1} yield to {2}\""))
    if all(isinstance(p, int) for p in parts):
        raise GolscError(error("V212", "template has no words", span, "add the words it reads as"))
    return Template(tuple(parts))


class _Builder:
    def __init__(self) -> None:
        self.sorts: dict[str, Sort] = {}
        self.parent_spans: dict[str, Span] = {}
        self.preds: dict[str, Predicate] = {}
        self.disjoint: set[frozenset[str]] = set()
        self.exclusive: list[ExclusiveDecl] = []
        self.nevers: list[NeverDecl] = []
        self.pred_decls: list[PredicateDecl] = []
        self.diags: list[Diagnostic] = []

    def _try(self, fn: object, *args: object) -> None:
        try:
            fn(*args)  # type: ignore[operator]
        except GolscError as exc:
            self.diags.extend(exc.diagnostics)

    def sort(self, d: SortDecl) -> None:
        if d.name in self.sorts:
            raise GolscError(error("V210", f"sort '{d.name}' is declared twice", d.span,
                                   f"first declared at {self.sorts[d.name].span}"))
        pred = camel(d.name)
        self.sorts[d.name] = Sort(d.name, d.parent, d.noun, pred, d.span)
        if d.parent_span is not None:
            self.parent_spans[d.name] = d.parent_span
        noun = d.noun
        template = Template((0, "is", article(noun), *noun.split()))
        self.preds[pred] = Predicate(pred, "observable", (d.name,), template,
                                     f"the entity is {article(noun)} {noun}", None, d.name, d.span)

    def check_sorts(self) -> None:
        for s in list(self.sorts.values()):
            if s.parent is not None and s.parent not in self.sorts:
                self.diags.append(error("V211", f"unknown sort '{s.parent}'",
                                        self.parent_spans.get(s.name, s.span),
                                        self._sort_hint(s.parent)))
                self.sorts[s.name] = Sort(s.name, None, s.noun, s.predicate, s.span)
        on_cycle: list[str] = []
        for s in self.sorts.values():
            seen: list[str] = []
            cur: str | None = s.name
            while cur is not None and cur not in seen:
                seen.append(cur)
                cur = self.sorts[cur].parent
            if cur == s.name:
                on_cycle.append(s.name)
        for name in on_cycle:
            s = self.sorts[name]
            self.diags.append(error("V215", f"sort '{name}' is its own ancestor",
                                    self.parent_spans.get(name, s.span),
                                    "break the cycle in the '<' parents"))
        for name in on_cycle:
            s = self.sorts[name]
            self.sorts[name] = Sort(s.name, None, s.noun, s.predicate, s.span)

    def _sort_hint(self, name: str) -> str:
        found = difflib.get_close_matches(name, list(self.sorts), n=1)
        return f"did you mean '{found[0]}'?" if found else "declare it with `sort`"

    def disjoint_decl(self, d: DisjointDecl) -> None:
        for name, span in d.sorts:
            if name not in self.sorts:
                self.diags.append(error("V211", f"unknown sort '{name}'", span,
                                        self._sort_hint(name)))
        names = [n for n, _ in d.sorts]
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                self.disjoint.add(frozenset((a, b)))

    def predicate(self, d: PredicateDecl) -> None:
        if d.name in self.preds:
            first = self.preds[d.name].span
            raise GolscError(error("V210", f"predicate '{d.name}' is declared twice", d.name_span,
                                   f"first declared at {first}; remove one declaration"))
        for name, span in d.sorts:
            if name not in self.sorts:
                raise GolscError(error("V211", f"unknown sort '{name}'", span,
                                       self._sort_hint(name)))
        if len(d.sorts) > 2:
            raise GolscError(error("V216", f"'{d.name}' has {len(d.sorts)} arguments; the language "
                                   "has monadic and dyadic predicates only", d.name_span,
                                   "fold the third argument into the predicate's meaning"))
        fields: dict[str, tuple[str, Span]] = {}
        for key, value, span in d.fields:
            if key in fields:
                raise GolscError(error("V213", f"'{key}' is given twice", span, "keep one"))
            fields[key] = (value, span)
        for key in ("reads", "means"):
            if key not in fields:
                raise GolscError(error("V213", f"'{d.name}' has no '{key}'", d.name_span,
                                       f"add `{key} \"...\"` under the declaration"))
        if "threshold" in fields and d.kind == "action":
            raise GolscError(error("V213", "only observable predicates have a threshold",
                                   fields["threshold"][1], "move the number into a rule's meaning"))
        template = parse_template(fields["reads"][0], len(d.sorts), d.kind, fields["reads"][1])
        threshold = fields["threshold"][0] if "threshold" in fields else None
        self.preds[d.name] = Predicate(d.name, d.kind, tuple(n for n, _ in d.sorts), template,
                                       fields["means"][0], threshold, None, d.span)

    def _declared(self, v: VLit | CLit) -> Predicate:
        """The declared predicate of a literal of a declaration, with its arity checked
        (V201, V202)."""
        p = self.preds.get(v.pred)
        if p is None:
            found = difflib.get_close_matches(v.pred, list(self.preds), n=1)
            raise GolscError(error("V201", f"unknown predicate '{v.pred}'", v.span,
                                   f"did you mean '{found[0]}'?" if found else "declare it"))
        if len(v.args) != p.arity:
            raise GolscError(error("V202", f"'{v.pred}' takes {p.arity} arguments, not "
                                   f"{len(v.args)}", v.span, "fix the argument list"))
        return p

    def pattern(self, v: VLit) -> Pattern:
        p = self._declared(v)
        modality = Modality(v.modality) if v.modality else None
        if (modality is None) != p.observable:
            raise GolscError(error("V217", "an action needs a modality and an observable takes "
                                   "none", v.span, "write `must A(x)` for an action, `P(x)` for an "
                                   "observable"))
        return Pattern(modality, v.pred, v.args)

    def never_lit(self, v: CLit) -> NeverLit:
        p = self._declared(v)
        if not p.observable:
            raise GolscError(error("V219", f"'{v.pred}' is an action: a constraint is over "
                                   "observables", v.span, "state what cannot be observed; "
                                   "duties that exclude each other are an `exclusive`"))
        if v.negated and p.sort_of is not None:
            raise GolscError(error("V219", f"'~{v.pred}' negates a sort, which scenes never "
                                   "report", v.span, "use a sort that is declared `disjoint`"))
        return NeverLit(v.negated, Pattern(None, v.pred, v.args))

    def never(self, d: NeverDecl) -> Never:
        c = Never(tuple(self.never_lit(v) for v in d.lits), d.span)
        if all(self.preds[x.pattern.pred].sort_of is not None for x in c.lits):
            raise GolscError(error("V219", "the constraint is over sorts only", d.span,
                                   "declare the sorts `disjoint` instead"))
        if len(c.variables) > 2:
            raise GolscError(error("V219", f"the constraint has {len(c.variables)} variables; "
                                   "constraints are over one or two entities", d.span,
                                   "split it, or state it with two variables"))
        return c

    def constraints(self) -> list[Never]:
        out = []
        for d in self.nevers:
            try:
                out.append(self.never(d))
            except GolscError as exc:
                self.diags.extend(exc.diagnostics)
        return out

    def exclusions(self) -> list[Exclusion]:
        out = []
        for d in self.exclusive:
            try:
                out.append(Exclusion(self.pattern(d.left), self.pattern(d.right), d.span))
            except GolscError as exc:
                self.diags.extend(exc.diagnostics)
        return out


def build_vocabulary(paths: list[Path], display: dict[Path, str] | None = None
                     ) -> tuple[Vocabulary, list[Diagnostic]]:
    """Load .vocab files (sorts first, across files) into a Vocabulary and its diagnostics."""
    b = _Builder()
    decls: list[object] = []
    for path in paths:
        try:
            src = read_source(path, (display or {}).get(path))
            decls.extend(parse_vocab_file(src).items)
        except GolscError as exc:
            b.diags.extend(exc.diagnostics)
    for d in decls:
        if isinstance(d, SortDecl):
            b._try(b.sort, d)
    b.check_sorts()
    for d in decls:
        if isinstance(d, DisjointDecl):
            b._try(b.disjoint_decl, d)
        elif isinstance(d, PredicateDecl):
            b._try(b.predicate, d)
        elif isinstance(d, ExclusiveDecl):
            b.exclusive.append(d)
        elif isinstance(d, NeverDecl):
            b.nevers.append(d)
    vocab = Vocabulary(dict(b.sorts), dict(b.preds), frozenset(b.disjoint),
                       tuple(b.exclusions()), tuple(str(p) for p in paths),
                       tuple(b.constraints()))
    return vocab, b.diags
