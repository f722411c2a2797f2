"""Lowering of IR rules to a stratified normal logic program, shared by every back end.

The closure engine, the ASP export and the Z3 encoding all read this program, so they agree on
what a rule means (docs/semantics.md). API (stable):

``lower(rules, vocab=None) -> Program``
    One `Clause` per (body disjunct, head modal atom). Raises `GolscError` with located
    diagnostics for what has no reading as a normal program (V208: a negation that does not
    end on an observable atom after NNF, or a negated `exists`; R414: a cycle through an
    exception; Q302/Q306: a variable that nothing binds). Pass the vocabulary whenever you
    have it: it adds the sort guards described below and checks that negated atoms are
    observable.

    Each rule's clauses and auxiliaries are cached by the identity of the rule and of the
    vocabulary (both frozen) while those objects live, so lowering the same rules again (every
    back end lowers them; a new `closure.Engine`) reuses them; the program is the same as a
    first lowering (tests/test_program.py checks it against a frozen reference copy).
    ``clear_cache()`` empties the cache (to measure a first lowering).

``Lit(pred, args, kind, naf=False)``
    ``kind`` is `Kind.OBSERVABLE` (``P(x)``: the scene reports P true),
    `Kind.REPORTED_FALSE` (``~P(x)``: the scene reports P false; ``Lit.name`` is ``"~P"``) or
    `Kind.DERIVED` (a modal atom named like ``MustYield``, or an exception auxiliary
    ``_unless_<RULE>_<n>``). ``naf=True`` is negation as failure ("not known"); lowering puts
    it only on exception auxiliaries. ``Lit.name`` is the program predicate: observables and
    their reported-false twins are two closed-world predicates of the scene.

``Clause(head, body, rule_id)``
    ``head :- body`` with variables as strings. Every clause is *safe*: each variable of the
    head and of a `naf` literal occurs in a positive body literal.

``Program(clauses, strata, components, auxiliaries)``
    ``strata``: the derived predicates of each stratum, lowest first (negation as failure only
    looks down). ``components``: the strongly connected components of the positive dependency
    graph in a topological order (a refinement of the strata; a component that is not recursive
    needs one pass). ``auxiliaries``: what each ``_unless_`` predicate stands for.

How a rule is lowered:

- the body goes to negation normal form (``->``, ``<->`` and ``~`` over compounds pushed down;
  ``~~A`` is ``A``) and then to DNF, one clause per disjunct;
- an ``exists y`` becomes a clause variable; a name already used by the rule (a prefix
  variable or an earlier ``exists``) is renamed ``y_1``, ``y_2``, ...;
- ``unless E``: E goes to DNF; its disjuncts are grouped by the rule variables they mention,
  each group defines one auxiliary ``_unless_<RULE>_<n>(those variables)`` (``-`` in the rule
  id becomes ``_``), and each clause of the rule gets ``not _unless_<RULE>_<n>(...)``;
- priorities (``lower(rules, vocab, priorities)``, the (higher, lower) pairs of
  `golsc_rules.ir.priority.Priorities`): for a higher rule H, a lower rule L, and heads h of
  H and l of L that a conclusion exclusion relates, an auxiliary
  ``_unless_<L>_by_<H>_<n>(l's arguments)`` is defined by H's clauses for h (its body, its
  own exceptions; variables mapped onto l's arguments), and L's clauses for l get
  ``not`` it (`Auxiliary.defeater` is H);
- sort guards (relativisation of the rule's universal variables to their inferred sorts): a
  clause gets a sort-predicate literal ``S(x)`` for a variable ``x`` of inferred sort ``S`` when
  no positive literal of the clause already puts ``x`` in a place of sort ``S`` or below. That
  binds variables that a disjunct does not mention, and keeps, e.g.,
  ``Stopped(x) -> must Proceed(x)`` with ``Proceed(vehicle)`` from concluding anything about a
  stopped pedestrian. Without a vocabulary only the unbound variables get a guard.
"""

from __future__ import annotations

import gc
import itertools
import re
import weakref
from collections.abc import Iterable
from dataclasses import dataclass, field
from enum import Enum
from operator import attrgetter

from golsc_rules.errors import Diagnostic, GolscError, Span, error
from golsc_rules.ir import formula as F
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.vocabulary import Vocabulary, camel

UNLESS_PREFIX = "_unless_"


class Kind(str, Enum):
    """What a literal's predicate is."""

    OBSERVABLE = "observable"
    REPORTED_FALSE = "reported_false"
    DERIVED = "derived"


@dataclass(frozen=True)
class Lit:
    """A literal over variables (or, in a ground atom, entities)."""

    pred: str
    args: tuple[str, ...]
    kind: Kind = Kind.OBSERVABLE
    naf: bool = False
    span: Span | None = field(default=None, compare=False, repr=False)

    @property
    def name(self) -> str:
        """The program predicate: ``~P`` for a reported-false observable, else ``pred``."""
        return "~" + self.pred if self.kind is Kind.REPORTED_FALSE else self.pred

    @property
    def hidden(self) -> bool:
        """Exception auxiliaries are not reported as conclusions."""
        return is_auxiliary(self.pred)

    def __str__(self) -> str:
        return ("not " if self.naf else "") + f"{self.name}({', '.join(self.args)})"


@dataclass(frozen=True)
class Clause:
    """``head :- body``: the head holds for every binding that satisfies the body."""

    head: Lit
    body: tuple[Lit, ...]
    rule_id: str
    span: Span | None = field(default=None, compare=False, repr=False)

    @property
    def variables(self) -> tuple[str, ...]:
        """The clause's variables, in order of first occurrence (head first)."""
        args = list(self.head.args)
        for lit in self.body:
            args += lit.args
        return tuple(dict.fromkeys(args))

    def __str__(self) -> str:
        return f"{self.head} :- {', '.join(map(str, self.body))}.  % {self.rule_id}"


@dataclass(frozen=True)
class Auxiliary:
    """An exception auxiliary: which rule, its parameters, the exception disjuncts it holds.

    A priority's auxiliary (``_unless_<LOWER>_by_<HIGHER>_<n>``) has a `defeater`, the higher
    rule, whose firing its disjuncts are (the higher rule's clauses for one head, exceptions
    included), and the `conclusion` of the higher rule that defeats the lower one's."""

    name: str
    rule_id: str
    args: tuple[str, ...]
    disjuncts: tuple[tuple[Lit, ...], ...]
    defeater: str | None = None
    conclusion: Lit | None = None


@dataclass(frozen=True)
class Program:
    """A stratified normal program: clauses, strata and components of derived predicates."""

    clauses: tuple[Clause, ...]
    strata: tuple[tuple[str, ...], ...]
    components: tuple[tuple[str, ...], ...]
    auxiliaries: tuple[Auxiliary, ...] = ()

    @property
    def derived(self) -> tuple[str, ...]:
        """Every derived predicate, by stratum."""
        return tuple(p for s in self.strata for p in s)

    def stratum_of(self, pred: str) -> int:
        return next(i for i, s in enumerate(self.strata) if pred in s)

    def stratum_clauses(self, index: int) -> tuple[Clause, ...]:
        preds = set(self.strata[index])
        return tuple(c for c in self.clauses if c.head.pred in preds)

    def auxiliary(self, name: str) -> Auxiliary | None:
        return next((a for a in self.auxiliaries if a.name == name), None)

    def inputs(self) -> tuple[str, ...]:
        """The scene predicates the program reads (``P`` and ``~P`` names), sorted."""
        return tuple(sorted({lit.name for c in self.clauses for lit in c.body
                             if lit.kind is not Kind.DERIVED}))


def restrict(program: Program, inputs: Iterable[str]) -> Program:
    """The clauses of the program that can fire on scenes whose atoms have these names
    (``P`` and ``~P``), with its strata and components kept in their order: a clause whose
    positive premise names neither one of the inputs nor the head of a clause that can fire
    never fires, so every closure over such a scene is the same in both programs."""
    names = set(inputs)
    heads: set[str] = set()
    alive = [False] * len(program.clauses)
    grew = True
    while grew:
        grew = False
        for i, c in enumerate(program.clauses):
            if not alive[i] and all(
                    lit.naf or (lit.pred in heads if lit.kind is Kind.DERIVED
                                else lit.name in names) for lit in c.body):
                alive[i] = grew = True
                heads.add(c.head.pred)
    clauses = tuple(c for c, a in zip(program.clauses, alive) if a)
    return Program(clauses,
                   tuple(t for t in (tuple(p for p in s if p in heads) for s in program.strata)
                         if t),
                   tuple(t for t in (tuple(p for p in c if p in heads)
                                     for c in program.components) if t),
                   tuple(a for a in program.auxiliaries if a.name in heads))


def is_auxiliary(pred: str) -> bool:
    return pred.startswith(UNLESS_PREFIX)


def auxiliary_name(rule_id: str, n: int) -> str:
    return f"{UNLESS_PREFIX}{re.sub(r'[^A-Za-z0-9]', '_', rule_id)}_{n}"


# ---- lowering ---------------------------------------------------------------------------------
Conj = tuple[Lit, ...]
_new = object.__new__
_PRED = attrgetter("pred")
_NO_ENV: dict[str, str] = {}


def _lit(pred: str, args: tuple[str, ...], kind: Kind, naf: bool = False,
         span: Span | None = None) -> Lit:
    """``Lit(...)`` without the frozen dataclass's one ``object.__setattr__`` per field: lowering
    makes a few thousand literals, and this is a third of the cost (the same object)."""
    lit = _new(Lit)
    d = lit.__dict__
    d["pred"], d["args"], d["kind"], d["naf"], d["span"] = pred, args, kind, naf, span
    return lit


def _clause(head: Lit, body: Conj, rule_id: str, span: Span | None) -> Clause:
    """``Clause(...)``, built as `_lit` builds a literal."""
    clause = _new(Clause)
    d = clause.__dict__
    d["head"], d["body"], d["rule_id"], d["span"] = head, body, rule_id, span
    return clause


class _Lowering:
    """One rule's lowering: fresh names for `exists` variables and NNF/DNF of its formulas."""

    def __init__(self, rule: Rule, vocab: Vocabulary | None) -> None:
        self.rule = rule
        self.vocab = vocab
        self.used: set[str] = set(rule.logic.variables)

    def fresh(self, name: str) -> str:
        if name not in self.used:
            self.used.add(name)
            return name
        for k in itertools.count(1):
            candidate = f"{name}_{k}"
            if candidate not in self.used:
                self.used.add(candidate)
                return candidate
        raise AssertionError("unreachable")

    def dnf(self, f: F.Formula, positive: bool = True,
            env: dict[str, str] | None = None) -> list[Conj]:
        """The disjuncts of f (or of ~f), each a conjunction of literals."""
        if env is None:
            env = _NO_ENV  # never written: `exists` extends a copy
        t = type(f)
        if t is F.Atom:
            if positive:  # the common case, inlined
                args = tuple(map(env.get, f.args, f.args)) if env else f.args  # type: ignore
                return [(_lit(f.pred, args, Kind.OBSERVABLE, False, f.span),)]  # type: ignore
            return [(self._atom(f, positive, env),)]  # type: ignore[arg-type]
        if t is F.And or t is F.Or:
            parts = [self.dnf(a, positive, env) for a in f.args]  # type: ignore[union-attr, arg-type]
            return _product(parts) if (t is F.And) == positive else _union(parts)
        if t is F.Not:
            return self.dnf(f.arg, not positive, env)  # type: ignore[union-attr]
        if isinstance(f, F.Modal):
            if not positive:
                raise self._bad_negation(f, "a conclusion cannot be negated")
            args = tuple(map(env.get, f.atom.args, f.atom.args)) if env else f.atom.args
            return [(_lit(f.name, args, Kind.DERIVED, False, f.span),)]
        if isinstance(f, F.Exists):
            if not positive:
                raise self._bad_negation(f, "a negated `exists` has no reading as a rule")
            return self.dnf(f.body, True, {**env, f.var: self.fresh(f.var)})
        if isinstance(f, (F.And, F.Or, F.Atom, F.Not)):  # a subclass: the same as its base
            return self._dnf_subclass(f, positive, env)
        if isinstance(f, F.Implies):  # A -> B is ~A | B
            left, right = self.dnf(f.left, not positive, env), self.dnf(f.right, positive, env)
            return _union([left, right]) if positive else _product([left, right])
        return self._iff(f, positive, env)

    def _dnf_subclass(self, f: F.Formula, positive: bool, env: dict[str, str]) -> list[Conj]:
        if isinstance(f, F.Atom):
            return [(self._atom(f, positive, env),)]
        if isinstance(f, F.Not):
            return self.dnf(f.arg, not positive, env)
        parts = [self.dnf(a, positive, env) for a in f.args]  # type: ignore[union-attr]
        return _product(parts) if isinstance(f, F.And) == positive else _union(parts)

    def _iff(self, f: F.Iff, positive: bool, env: dict[str, str]) -> list[Conj]:
        # A <-> B is (A & B) | (~A & ~B); its negation (A & ~B) | (~A & B)
        a, na = self.dnf(f.left, True, env), self.dnf(f.left, False, env)
        b, nb = self.dnf(f.right, True, env), self.dnf(f.right, False, env)
        if positive:
            return _union([_product([a, b]), _product([na, nb])])
        return _union([_product([a, nb]), _product([na, b])])

    def _atom(self, f: F.Atom, positive: bool, env: dict[str, str]) -> Lit:
        args = tuple(map(env.get, f.args, f.args)) if env else f.args
        if positive:
            return _lit(f.pred, args, Kind.OBSERVABLE, False, f.span)
        pred = self.vocab.predicates.get(f.pred) if self.vocab is not None else None
        if pred is not None and not pred.observable:
            raise self._bad_negation(f, f"'{f.pred}' is an action: only observables can be "
                                     "reported false")
        return _lit(f.pred, args, Kind.REPORTED_FALSE, False, f.span)

    def _bad_negation(self, f: F.Formula, why: str) -> GolscError:
        return GolscError(error(
            "V208", f"rule {self.rule.id}: {why} (negation, also through `->` or `<->`, "
            "may only apply to observable atoms)", f.span or self.rule.span,
            "state the condition as an exception with `unless`, or negate observable atoms"))


def _product(parts: list[list[Conj]]) -> list[Conj]:
    # repeated literals are dropped once, at the end: dropping them along the way, keeping
    # first occurrences, gives the same conjunctions
    if all(len(disjuncts) == 1 for disjuncts in parts):  # a conjunction of literals
        conj: Conj = ()
        for disjuncts in parts:
            conj += disjuncts[0]
        return [_dedup(conj)]
    out: list[Conj] = [()]
    for disjuncts in parts:
        out = [c + d for c in out for d in disjuncts]
    return [_dedup(c) for c in out]


def _dedup(conj: Conj) -> Conj:
    """The conjunction without repeated literals, first occurrences kept. Equal literals share
    a predicate: when no two do, there is nothing to drop (and nothing to hash)."""
    if len(conj) < 2 or len(set(map(_PRED, conj))) == len(conj):
        return conj
    return tuple(dict.fromkeys(conj))


def _union(parts: list[list[Conj]]) -> list[Conj]:
    flat = [c for disjuncts in parts for c in disjuncts]
    if len(flat) < 2 or len({tuple(map(_PRED, c)) for c in flat}) == len(flat):
        return flat  # equal conjunctions have the same predicates in the same order
    return list(dict.fromkeys(flat))


def lower(rules: Iterable[Rule], vocab: Vocabulary | None = None,
          priorities: Iterable[tuple[str, str]] = ()) -> Program:
    """Lower checked IR rules to a stratified normal program (see the module docstring);
    `priorities` are (higher, lower) rule ids, the corpus's relation (`Priorities.pairs`)."""
    pairs = tuple(sorted(set(priorities)))
    if not gc.isenabled():
        return _lower(rules, vocab, pairs)
    # Thousands of small acyclic objects: with the cyclic collector on, they set off
    # collections that walk the whole process; reference counting frees them all the same.
    gc.disable()
    try:
        return _lower(rules, vocab, pairs)
    finally:
        gc.enable()


def _lower(rules: Iterable[Rule], vocab: Vocabulary | None,
           pairs: tuple[tuple[str, str], ...] = ()) -> Program:
    clauses: list[Clause] = []
    auxiliaries: list[Auxiliary] = []
    diags: list[Diagnostic] = []
    taken: set[str] = set()
    sorts = _Sorts(vocab)
    entries: list[_Entry] = []
    lowered: dict[str, tuple[Rule, _Entry]] = {}
    for rule in rules:
        try:
            entry = _lower_cached(rule, vocab, taken, sorts)
        except GolscError as exc:
            diags.extend(exc.diagnostics)
            continue
        entries.append(entry)
        lowered.setdefault(rule.id, (rule, entry))
        clauses.extend(entry[0])
        auxiliaries.extend(entry[1])
    if diags:
        raise GolscError(diags)
    # the same entries, in the same order: the program made from them before (same clauses)
    key = (id(vocab), tuple(map(id, entries)), pairs)
    found = _PROGRAMS.get(key)
    if found is not None and all(a is b for a, b in zip(found[0], entries)):
        return found[1]
    if pairs:
        clauses, auxiliaries = _prioritise(clauses, auxiliaries, lowered, pairs, vocab)
    strata, components = stratify(clauses, auxiliaries)
    program = Program(tuple(clauses), strata, components, tuple(auxiliaries))
    if len(_PROGRAMS) >= 4:  # a few rule sets at a time; the entries are held, so ids stay theirs
        del _PROGRAMS[next(iter(_PROGRAMS))]
    _PROGRAMS[key] = (tuple(entries), program)
    return program


class _Sorts:
    """What the sort guards ask of the vocabulary, memoised for one `lower` call."""

    def __init__(self, vocab: Vocabulary | None) -> None:
        self.vocab = vocab
        self._places: dict[tuple[str, Kind], tuple[str, ...]] = {}
        self._sub: dict[tuple[str, str], bool] = {}
        self._guard: dict[tuple[str, str], Lit] = {}

    def places(self, lit: Lit) -> tuple[str, ...]:
        """The argument sorts of the literal's vocabulary predicate (none if it has none)."""
        key = (lit.pred, lit.kind)
        found = self._places.get(key)
        if found is None:
            pred = self.vocab.predicates.get(_base(lit)) if self.vocab is not None else None
            found = self._places[key] = pred.sorts if pred is not None else ()
        return found

    def is_subsort(self, sub: str, sup: str) -> bool:
        found = self._sub.get((sub, sup))
        if found is None:
            found = self._sub[(sub, sup)] = self.vocab.is_subsort(sub, sup)  # type: ignore
        return found

    def sorted_by(self, conj: Conj, var: str, sort: str) -> bool:
        """Whether a literal of `conj` puts `var` in a place of sort `sort` or below."""
        for lit in conj:
            for a, s in zip(lit.args, self.places(lit)):
                if a == var and self.is_subsort(s, sort):
                    return True
        return False

    def guard(self, sort: str, var: str) -> Lit:
        found = self._guard.get((sort, var))
        if found is None:
            pred = self.vocab.sort_predicate(sort) if self.vocab is not None else camel(sort)
            found = self._guard[(sort, var)] = _lit(pred, (var,), Kind.OBSERVABLE)
        return found


# One rule's clauses and auxiliaries, by the identity of the rule and of the vocabulary (both
# frozen): a process lowers the same rules again and again (the closure engine, the ASP export
# and the Z3 encoding each lower them; `Engine`s made anew). Entries go with their objects.
_Entry = tuple[list[Clause], list[Auxiliary]]
_CACHE: dict[tuple[int, int], _Entry] = {}


def _lower_cached(rule: Rule, vocab: Vocabulary | None, taken: set[str], sorts: _Sorts
                  ) -> _Entry:
    """`_lower_rule`, from the cache when the rule's auxiliary names are still free (they are
    the names a rule gets when none of its are taken: the cached ones are those)."""
    key = (id(rule), id(vocab))
    hit = _CACHE.get(key)
    if hit is not None and not any(a.name in taken for a in hit[1]):
        taken.update(a.name for a in hit[1])
        return hit
    out = _lower_rule(rule, vocab, taken, sorts)
    if hit is None and [a.name for a in out[1]] == [auxiliary_name(rule.id, n + 1)
                                                     for n in range(len(out[1]))]:
        _remember(key, rule, vocab, out)
    return out


def _remember(key: tuple[int, int], rule: Rule, vocab: Vocabulary | None, entry: _Entry) -> None:
    def forget(_: object) -> None:
        _CACHE.pop(key, None)
        _REFS.pop(key, None)

    try:  # the references live as long as the entry; the callbacks drop it with its objects
        refs = (weakref.ref(rule, forget), weakref.ref(vocab, forget) if vocab else None)
    except TypeError:  # not weakly referable: no cache
        return
    _CACHE[key] = entry
    _REFS[key] = refs


_REFS: dict[tuple[int, int], tuple[weakref.ref, weakref.ref | None]] = {}
# whole programs by the entries they were made of and the priorities (`_lower`)
_PROGRAMS: dict[tuple[int, tuple[int, ...], tuple[tuple[str, str], ...]],
                tuple[tuple[_Entry, ...], Program]] = {}


def clear_cache() -> None:
    """Forget every cached rule lowering (to measure a first lowering, as in a new process)."""
    _CACHE.clear()
    _REFS.clear()
    _PROGRAMS.clear()


def _lower_rule(rule: Rule, vocab: Vocabulary | None, taken: set[str], sorts: _Sorts
                ) -> tuple[list[Clause], list[Auxiliary]]:
    low = _Lowering(rule, vocab)
    body = low.dnf(rule.logic.body)
    aux_clauses, auxes = _exceptions(rule, low, taken)
    unless = rule.logic.unless
    naf = tuple(_lit(a.name, a.args, Kind.DERIVED, True,
                     unless.span if unless is not None else None) for a in auxes)
    heads = [_lit(head.name, head.atom.args, Kind.DERIVED, False, head.span)
             for head in rule.logic.heads]
    rule_sorts = dict(rule.sorts)
    variables = rule.logic.variables
    needed = {v for lit in naf for v in lit.args}
    out: list[Clause] = []
    for conj in body:
        bound = {v for lit in conj for v in lit.args}
        for h in heads:
            wanted = [v for v in variables if v in bound or v in needed or v in h.args]
            guards = _guards(rule, sorts, conj, bound, rule_sorts, wanted)
            out.append(_clause(h, conj + guards + naf, rule.id, rule.span))
    return out + aux_clauses, auxes


def _exceptions(rule: Rule, low: _Lowering, taken: set[str]
                ) -> tuple[list[Clause], list[Auxiliary]]:
    unless = rule.logic.unless
    if unless is None:
        return [], []
    universal = rule.logic.variables
    groups: dict[tuple[str, ...], list[Conj]] = {}
    for conj in low.dnf(unless):
        mentioned = {v for lit in conj for v in lit.args}
        groups.setdefault(tuple(v for v in universal if v in mentioned), []).append(conj)
    clauses: list[Clause] = []
    auxes: list[Auxiliary] = []
    prefix = auxiliary_name(rule.id, 0)[:-1]  # the name without its number
    n = 0
    for args, disjuncts in groups.items():
        n += 1
        while f"{prefix}{n}" in taken:
            n += 1
        name = f"{prefix}{n}"
        taken.add(name)
        auxes.append(Auxiliary(name, rule.id, args, tuple(disjuncts)))
        head = _lit(name, args, Kind.DERIVED, False, unless.span)
        clauses.extend(_clause(head, conj, rule.id, rule.span) for conj in disjuncts)
    return clauses, auxes


def _guards(rule: Rule, sorts: _Sorts, conj: Conj, bound: set[str], rule_sorts: dict[str, str],
            wanted: list[str]) -> tuple[Lit, ...]:
    """Sort-predicate literals for the rule variables the positive literals do not sort."""
    out: list[Lit] = []
    checked = sorts.vocab is not None
    for v in wanted:
        sort = rule_sorts.get(v)
        if v in bound and (not checked or sort is None or sorts.sorted_by(conj, v, sort)):
            continue
        if sort is None:
            raise GolscError(_unbound(rule, v))
        out.append(sorts.guard(sort, v))
    return tuple(out)


def _base(lit: Lit) -> str:
    """The vocabulary predicate of a literal (the action of a modal atom)."""
    if lit.kind is not Kind.DERIVED:
        return lit.pred
    for prefix, _ in F.MODAL_PREFIXES:
        if lit.pred.startswith(prefix):
            return lit.pred[len(prefix):]
    return lit.pred


def _unbound(rule: Rule, var: str) -> Diagnostic:
    return error("Q302", f"rule {rule.id}: nothing binds '{var}' in some case of its condition",
                 rule.span, f"mention '{var}' in every alternative of the condition")


# ---- priorities -------------------------------------------------------------------------------
def defeat_name(lower_id: str, higher_id: str, n: int) -> str:
    """``_unless_<LOWER>_by_<HIGHER>_<n>``: never the name of a rule's own exception."""
    safe = re.compile(r"[^A-Za-z0-9]")
    return f"{UNLESS_PREFIX}{safe.sub('_', lower_id)}_by_{safe.sub('_', higher_id)}_{n}"


def _prioritise(clauses: list[Clause], auxiliaries: list[Auxiliary],
                lowered: dict[str, tuple[Rule, _Entry]], pairs: tuple[tuple[str, str], ...],
                vocab: Vocabulary | None) -> tuple[list[Clause], list[Auxiliary]]:
    """The program with each priority's defeats: for a higher rule H and a lower rule L whose
    heads h and l are exclusive on some instance, an auxiliary holds where H's clauses for h
    fire (mapped onto l's arguments), and L's clauses for l get `not` that auxiliary. The
    auxiliary reads H's body and H's own exceptions only, never its own defeats, so the
    program stays stratified whenever H's body does not depend on what L concludes."""
    from golsc_rules.ir.priority import defeats  # priority.py reads the IR rules

    extra: dict[tuple[str, str, tuple[str, ...]], list[Lit]] = {}  # (L, head, args) -> nafs
    new_clauses: list[Clause] = []
    new_aux: list[Auxiliary] = []
    for hi, lo in pairs:
        if hi not in lowered or lo not in lowered or hi == lo:
            continue
        (high, (high_clauses, _)), (low, _) = lowered[hi], lowered[lo]
        for n, d in enumerate(defeats(high, low, vocab), 1):
            name = defeat_name(lo, hi, n)
            mapping = dict(d.mapping)
            covered = {mapping[v] for v in d.high.atom.args}
            args = tuple(a for a in dict.fromkeys(d.low.atom.args) if a in covered)
            own = [c for c in high_clauses
                   if c.head.pred == d.high.name and c.head.args == d.high.atom.args]
            bodies = [_renamed_body(c, mapping) for c in own]
            head = _lit(name, args, Kind.DERIVED, False, d.high.span)
            new_clauses.extend(_clause(head, b, hi, c.span) for b, c in zip(bodies, own))
            conclusion = _lit(d.high.name, tuple(mapping[a] for a in d.high.atom.args),
                              Kind.DERIVED)
            new_aux.append(Auxiliary(name, lo, args, tuple(bodies), hi, conclusion))
            extra.setdefault((lo, d.low.name, d.low.atom.args), []).append(
                _lit(name, args, Kind.DERIVED, True, d.low.span))
    out = [c if (found := extra.get((c.rule_id, c.head.pred, c.head.args))) is None
           or is_auxiliary(c.head.pred) else _clause(c.head, c.body + tuple(found), c.rule_id,
                                                     c.span)
           for c in clauses]
    return out + new_clauses, auxiliaries + new_aux


def defeat_text(aux: Auxiliary, args: tuple[str, ...]) -> str:
    """What a priority's auxiliary says on its entities:
    `SH-013 concludes MustYield(m1, v1) (priority SH-013 > LN-021)`."""
    env = dict(zip(aux.args, args))
    c = aux.conclusion
    atom = f"{c.pred}({', '.join(env.get(a, a) for a in c.args)})" if c is not None else "?"
    return f"{aux.defeater} concludes {atom} (priority {aux.defeater} > {aux.rule_id})"


def _renamed_body(c: Clause, mapping: dict[str, str]) -> Conj:
    """The clause's body with the rule variables mapped, its other variables (renamed
    `exists`) given names that none of the mapped ones takes."""
    env = dict(mapping)
    taken = set(env.values())
    for v in c.variables:
        if v not in env:
            name, k = v, 0
            while name in taken:
                k += 1
                name = f"{v}_{k}"
            env[v] = name
            taken.add(name)
    return tuple(_lit(b.pred, tuple(env[a] for a in b.args), b.kind, b.naf, b.span)
                 for b in c.body)


# ---- stratification ---------------------------------------------------------------------------
def stratify(clauses: Iterable[Clause], auxiliaries: Iterable[Auxiliary] = ()
             ) -> tuple[tuple[tuple[str, ...], ...], tuple[tuple[str, ...], ...]]:
    """(strata, components) of the derived predicates; GolscError on a cycle through `not`
    (the auxiliaries name the priority behind a cycle through a defeat)."""
    defeaters = {a.name: a for a in auxiliaries if a.defeater is not None}
    clauses = list(clauses)
    nodes: dict[str, None] = {}
    edges: dict[tuple[str, str], Clause | None] = {}
    derived = Kind.DERIVED
    for c in clauses:
        head = c.head.pred
        nodes[head] = None
        for lit in c.body:
            if lit.kind is derived:
                nodes[lit.pred] = None
                key = (lit.pred, head)
                if lit.naf:
                    edges[key] = c  # the last clause with this exception names the cycle
                elif key not in edges:
                    edges[key] = None
    comps = _components(list(nodes), list(edges))
    comp_of = {p: i for i, comp in enumerate(comps) for p in comp}
    level = [0] * len(comps)
    incoming: dict[int, list[tuple[int, bool]]] = {}
    for (a, b), neg in edges.items():
        if comp_of[a] == comp_of[b] and neg is not None:
            raise GolscError(_cycle(neg, a, b, defeaters.get(a)))
        incoming.setdefault(comp_of[b], []).append((comp_of[a], neg is not None))
    for i in range(len(comps)):  # components are in topological order
        level[i] = max((level[j] + int(neg) for j, neg in incoming.get(i, ()) if j != i),
                       default=0)
    strata: list[list[str]] = [[] for _ in range(max(level, default=-1) + 1)]
    for k, comp in zip(level, comps):
        strata[k] += comp
    return tuple(tuple(sorted(s)) for s in strata), tuple(tuple(c) for c in comps)


def _cycle(clause: Clause, premise: str, conclusion: str, aux: Auxiliary | None = None
           ) -> Diagnostic:
    if aux is not None:
        return error("R414", f"the priority {aux.defeater} > {aux.rule_id} is not stratified: "
                     f"whether {aux.defeater} fires depends on {conclusion}, which "
                     f"{aux.rule_id} concludes", clause.span,
                     f"state {aux.defeater}'s conditions with observables, or drop the priority")
    return error("R414", f"rule {clause.rule_id} concludes {conclusion} unless {premise}, but "
                 f"{premise} depends on {conclusion}: the exception is not stratified",
                 clause.span, "write the exception with observable conditions instead")


def _components(nodes: list[str], edges: list[tuple[str, str]]) -> list[list[str]]:
    """Strongly connected components in topological order (iterative Tarjan), members sorted."""
    succ: dict[str, list[str]] = {n: [] for n in nodes}
    for a, b in edges:
        succ[a].append(b)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    out: list[list[str]] = []
    for root in sorted(nodes):
        if root in index:
            continue
        work = [(root, iter(sorted(succ[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, it = work[-1]
            nxt = next(it, None)
            if nxt is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    comp = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        comp.append(w)
                        if w == node:
                            break
                    out.append(sorted(comp))
            elif nxt not in index:
                index[nxt] = low[nxt] = len(index)
                stack.append(nxt)
                on_stack.add(nxt)
                work.append((nxt, iter(sorted(succ[nxt]))))
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
    out.reverse()  # Tarjan emits sinks first
    return out
