"""What the SMT-LIB and TPTP exports write, independent of their syntax (no solver imported).

- `completion(program)`: the first-order Clark completion of each derived predicate, one
  definition `P(A1..An) <-> case_1 | ... | case_m` whose cases are the clause bodies with their
  other variables existentially quantified. The rules alone, read classically.
- `ground(program, scene)`: the program grounded over one scene, closure-equivalent. Scene
  atoms are closed world: an instance whose body needs a scene atom the scene does not report is
  left out, so the scene atoms left in bodies are all reported facts. Each derived ground atom
  is defined by the disjunction of its instances' bodies (`not` for exceptions). A recursive
  component of n atoms is unrolled into n stages (stage i uses the component's atoms of stage
  i-1, stage 0 is false; the last stage is the atom): the least fixed point without arithmetic,
  so the definitions have exactly one model, the perfect model, which is the closure.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

from golsc_rules.ir.program import Clause, Kind, Lit, Program
from golsc_rules.ir.scene import Scene


# ---- the rules alone: first-order completion ----------------------------------------------------
@dataclass(frozen=True)
class Case:
    """One clause body in a predicate's definition: exists `local`. `equal` & `body`."""

    rule_id: str
    local: tuple[str, ...]
    equal: tuple[tuple[str, str], ...]
    body: tuple[Lit, ...]


@dataclass(frozen=True)
class Definition:
    """`pred(params) <-> case_1 | ... | case_m` (no case: the predicate is always false)."""

    pred: str
    params: tuple[str, ...]
    cases: tuple[Case, ...]


def completion(program: Program) -> tuple[Definition, ...]:
    """The completion of every derived predicate, in the program's component order."""
    by_head: dict[str, list[Clause]] = defaultdict(list)
    for c in program.clauses:
        by_head[c.head.pred].append(c)
    used = {lit.pred for c in program.clauses for lit in c.body if lit.kind is Kind.DERIVED}
    out = []
    for comp in program.components:
        for pred in comp:
            clauses = by_head.get(pred, [])
            if not clauses and pred not in used:
                continue
            arity = len(clauses[0].head.args) if clauses else _arity(program, pred)
            params = _params(arity, {v for c in clauses for v in c.variables})
            out.append(Definition(pred, params, tuple(_case(c, params) for c in clauses)))
    return tuple(out)


def _arity(program: Program, pred: str) -> int:
    return next(len(lit.args) for c in program.clauses for lit in c.body if lit.pred == pred)


def _params(arity: int, taken: set[str]) -> tuple[str, ...]:
    """Parameter names a1, a2, ... that no clause variable uses."""
    stem = "a"
    while any(f"{stem}{i + 1}" in taken for i in range(arity)):
        stem += "a"
    return tuple(f"{stem}{i + 1}" for i in range(arity))


def _case(c: Clause, params: tuple[str, ...]) -> Case:
    rename: dict[str, str] = {}
    equal = []
    for p, v in zip(params, c.head.args):
        if v in rename:
            equal.append((rename[v], p))
        else:
            rename[v] = p
    body = tuple(Lit(b.pred, tuple(rename.get(a, a) for a in b.args), b.kind, b.naf)
                 for b in c.body)
    local = tuple(v for v in c.variables if v not in rename)
    return Case(c.rule_id, local, tuple(equal), body)


# ---- over one scene: the ground completion ----------------------------------------------------
@dataclass(frozen=True, order=True)
class Symbol:
    """A ground atom; `stage` is set for the unrolled copies of a recursive atom."""

    name: str
    args: tuple[str, ...]
    stage: int | None = None

    def __str__(self) -> str:
        text = f"{self.name}({', '.join(self.args)})"
        return text if self.stage is None else f"{text}@{self.stage}"


@dataclass(frozen=True)
class GroundDef:
    """`atom <-> body_1 | ... | body_m`, a body being (symbol, positive) pairs."""

    atom: Symbol
    bodies: tuple[tuple[tuple[Symbol, bool], ...], ...]
    rule_ids: tuple[str, ...]


@dataclass(frozen=True)
class GroundProgram:
    """The scene's entities and facts, and the definitions of the derived atoms, lowest
    component first; `hidden` are the exception auxiliaries' atoms."""

    entities: tuple[str, ...]
    facts: tuple[Symbol, ...]
    defs: tuple[GroundDef, ...]
    derived: tuple[Symbol, ...]
    hidden: frozenset[Symbol]


def rules_of(program: Program, pred: str, rule_ids: Sequence[str]) -> str:
    """The rules behind a definition, for its comment; a priority's auxiliary says which rule
    it defeats: `SH-013 (priority over LN-021)`."""
    aux = program.auxiliary(pred)
    names = ", ".join(dict.fromkeys(rule_ids)) or "no rule"
    if aux is not None and aux.defeater is not None:
        return f"{names} (priority over {aux.rule_id})"
    return names


def ground(program: Program, scene: Scene) -> GroundProgram:
    """Ground the program over the scene (see the module docstring)."""
    facts = [Symbol(("~" if f.negated else "") + f.atom.pred, f.atom.args) for f in scene.facts]
    rel: dict[str, set[tuple[str, ...]]] = defaultdict(set)
    for s in facts:
        rel[s.name].add(s.args)
    instances = _instances(program, rel)
    aux = {a.name for a in program.auxiliaries}
    defs: list[GroundDef] = []
    derived: list[Symbol] = []
    for comp in program.components:
        atoms = sorted(Symbol(p, args) for p in comp for args in rel.get(p, ()))
        naf = sorted({s for c, env in instances for b in c.body if b.naf and b.pred in comp
                      for s in [_symbol(b, env)] if s.args not in rel.get(b.pred, ())})
        derived.extend(atoms)
        defs.extend(_define(comp, atoms, naf, instances, _recursive(program, comp)))
    hidden = frozenset(s for s in derived if s.name in aux)
    return GroundProgram(tuple(n for n, _ in scene.entities), tuple(dict.fromkeys(facts)),
                         tuple(defs), tuple(derived), hidden)


def _symbol(lit: Lit, env: dict[str, str], stage: int | None = None) -> Symbol:
    return Symbol(lit.name, tuple(env[a] for a in lit.args), stage)


def _instances(program: Program, rel: dict[str, set[tuple[str, ...]]]
               ) -> list[tuple[Clause, dict[str, str]]]:
    """Every clause instance whose positive literals hold in the scene plus the derived atoms
    some instance can conclude (a fixed point that ignores `not`: an over-approximation)."""
    seen: set[tuple[int, tuple[tuple[str, str], ...]]] = set()
    out: list[tuple[Clause, dict[str, str]]] = []
    changed = True
    while changed:
        changed = False
        for i, c in enumerate(program.clauses):
            for env in list(_join([b for b in c.body if not b.naf], rel, {})):
                key = (i, tuple(sorted(env.items())))
                if key in seen:
                    continue
                seen.add(key)
                out.append((c, env))
                head = tuple(env[a] for a in c.head.args)
                if head not in rel[c.head.pred]:
                    rel[c.head.pred].add(head)
                    changed = True
    order = {id(c): i for i, c in enumerate(program.clauses)}
    out.sort(key=lambda ce: (order[id(ce[0])], sorted(ce[1].items())))
    return out


def _join(lits: list[Lit], rel: dict[str, set[tuple[str, ...]]], env: dict[str, str]
          ) -> Iterator[dict[str, str]]:
    if not lits:
        yield env
        return
    lit, rest = lits[0], lits[1:]
    for args in rel.get(lit.name, ()):  # any order: the instances are sorted afterwards
        new = dict(env)
        if all(new.setdefault(v, a) == a for v, a in zip(lit.args, args)):
            yield from _join(rest, rel, new)


def _recursive(program: Program, comp: tuple[str, ...]) -> bool:
    members = set(comp)
    return len(comp) > 1 or any(c.head.pred in members and any(
        b.pred in members and not b.naf for b in c.body) for c in program.clauses)


def _define(comp: tuple[str, ...], atoms: list[Symbol], absent: list[Symbol],
            instances: list[tuple[Clause, dict[str, str]]], recursive: bool
            ) -> list[GroundDef]:
    """The definitions of a component's atoms (unrolled when it is recursive); `absent` are
    atoms only named under `not` that nothing concludes (defined false)."""
    members = set(comp)
    mine = [(c, env) for c, env in instances if c.head.pred in members]
    out = [GroundDef(a, (), ()) for a in absent]
    if not recursive:
        return out + [_def(a, mine, members, None) for a in atoms]
    n = len(atoms)
    for stage in range(1, n + 1):
        out += [_def(Symbol(a.name, a.args, stage), mine, members, stage - 1) for a in atoms]
    # the atom is its last stage
    return out + [GroundDef(a, (((Symbol(a.name, a.args, n), True),),), ()) for a in atoms]


def _def(atom: Symbol, mine: list[tuple[Clause, dict[str, str]]], members: set[str],
         prev: int | None) -> GroundDef:
    bodies, rules = [], []
    for c, env in mine:
        if _symbol(c.head, env) != Symbol(atom.name, atom.args):
            continue
        body = []
        for b in c.body:
            stage = prev if b.kind is Kind.DERIVED and b.pred in members else None
            if stage == 0:
                break  # stage 0 is false: this body does not fire yet
            body.append((_symbol(b, env, stage), not b.naf))
        else:
            bodies.append(tuple(body))
            rules.append(c.rule_id)
    return GroundDef(atom, tuple(bodies), tuple(dict.fromkeys(rules)))
