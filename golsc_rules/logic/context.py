"""One corpus prepared for the checks: its lowered program and encodings, built once."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from golsc_rules.errors import Span
from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.program import Program, lower
from golsc_rules.ir.rules import Rule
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

    @cached_property
    def program(self) -> Program:
        return lower(self.rules, self.vocab, self.corpus.priorities.pairs)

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
