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

    return asp.export(lower(corpus.rules, corpus.vocabulary), scene)


EXPORTERS: dict[str, Exporter] = {
    "asp": export_asp,
}
