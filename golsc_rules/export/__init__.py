"""Exports of the corpus (and optionally a scene) to other tools' languages.

`EXPORTERS` maps a `--to` name to a function (corpus, scene or None) -> text; adding a format
is one entry here.
"""

from __future__ import annotations

from collections.abc import Callable

from golsc_rules.ir.corpus import Corpus
from golsc_rules.ir.scene import Scene

Exporter = Callable[[Corpus, "Scene | None"], str]


def export_asp(corpus: Corpus, scene: Scene | None = None) -> str:
    """clingo ASP: the lowered program, `#show` of the conclusions, the scene's facts."""
    from golsc_rules.export import asp
    from golsc_rules.ir.program import lower

    return asp.export(lower(corpus.rules, corpus.vocabulary, corpus.priorities.pairs), scene)


def export_smtlib(corpus: Corpus, scene: Scene | None = None) -> str:
    """SMT-LIB 2: the rules' first-order completion; with a scene, its ground completion."""
    from golsc_rules.export import smtlib
    from golsc_rules.ir.program import lower

    program = lower(corpus.rules, corpus.vocabulary, corpus.priorities.pairs)
    return smtlib.export(program, corpus.vocabulary, scene)


def export_tptp(corpus: Corpus, scene: Scene | None = None) -> str:
    """TPTP FOF: the rules' first-order completion; with a scene, its ground completion."""
    from golsc_rules.export import tptp
    from golsc_rules.ir.program import lower

    program = lower(corpus.rules, corpus.vocabulary, corpus.priorities.pairs)
    return tptp.export(program, corpus.vocabulary, scene)


EXPORTERS: dict[str, Exporter] = {
    "asp": export_asp,
    "smtlib": export_smtlib,
    "tptp": export_tptp,
}
