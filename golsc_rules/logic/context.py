"""One corpus prepared for the checks: its lowered program and encodings, built once."""

from __future__ import annotations

from dataclasses import dataclass
from collections.abc import Callable, Iterable
from functools import cached_property

from golsc_rules.errors import Span
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.program import Program, lower
from golsc_rules.ir.rules import Rule
from golsc_rules.logic.cache import Cones, VerdictCache
from golsc_rules.logic.fol import FolEncoding
from golsc_rules.logic.ground import Grounding
from golsc_rules.logic.solver import DEFAULT_BOUND, DEFAULT_TIMEOUT, limit


@dataclass(frozen=True)
class Options:
    timeout: float = DEFAULT_TIMEOUT  # [s] per solver call
    bound: int = DEFAULT_BOUND        # entities in the finite-domain encoding
    rlimit: int = 0                   # Z3 resource limit per check (0: none)


class Context:
    """The corpus, its program (golsc_rules/ir/program.py) and lazily built encodings."""

    def __init__(self, corpus: Corpus, options: Options | None = None) -> None:
        self.corpus = corpus
        self.vocab = corpus.vocabulary
        self.options = options or Options()
        self.rules: tuple[Rule, ...] = corpus.rules
        # rules some model of the grounding shows firing, shared by redundancy and vacuity
        self.fired: set[str] = set()
        self.cache: VerdictCache | None = None
        self.progress: Callable[[str], None] | None = None
        self._priorities = corpus.priorities.pairs

    def restricted(self, rule_ids: Iterable[str]) -> Context:
        """The same corpus with only these rules (a union of dependency cones: the checks'
        verdicts about them are the same as over the whole corpus); no cache."""
        ids = set(rule_ids)
        sub = Context(self.corpus, self.options)
        sub.rules = tuple(r for r in self.rules if r.id in ids)
        sub._priorities = frozenset((h, lo) for h, lo in self._priorities
                                   if h in ids and lo in ids)
        return sub

    def say(self, message: str) -> None:
        """Progress of a long check, for the command line to show (or not)."""
        if self.progress is not None:
            self.progress(message)

    @cached_property
    def cones(self) -> Cones:
        return Cones(self.program, self._priorities)

    @cached_property
    def program(self) -> Program:
        return lower(self.rules, self.vocab, self._priorities)

    @cached_property
    def fol(self) -> FolEncoding:
        return FolEncoding(self.vocab, self.program)

    @cached_property
    def ground(self) -> Grounding:
        g = Grounding(self.vocab, self.program, k=self.options.bound,
                      timeout=self.options.timeout).build()
        limit(g.solver, self.options.timeout, self.options.rlimit)
        # random phases (seeded, so deterministic) give the covering loops of redundancy and
        # vacuity models where many rules fire at once: fewer checks (measured 139 -> 87)
        g.solver.set("phase_selection", 5)
        g.solver.set("random_seed", 0)
        return g

    def span(self, rule_id: str) -> Span | None:
        rule = self.corpus.rule(rule_id)
        return rule.span if rule is not None else None

    def spans(self, rule_ids: tuple[str, ...]) -> tuple[Span | None, ...]:
        return tuple(self.span(r) for r in rule_ids)
