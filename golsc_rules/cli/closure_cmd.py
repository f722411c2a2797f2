"""`golsc-rules closure` (derived atoms of a scene, with derivations) and `golsc-rules export`."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from golsc_rules.cli.common import (
    EXIT_USAGE,
    ExtendRulesOpt,
    ExtendVocabOpt,
    RulesOpt,
    VocabOpt,
    load_corpus_or_exit,
    load_scene_or_exit,
    plural,
    print_diagnostics,
)
from golsc_rules.errors import GolscError


class ClosureFormat(str, Enum):
    text = "text"
    json = "json"


def register(app: typer.Typer) -> None:
    """Add the `closure` and `export` commands."""
    app.command("closure")(closure)
    app.command("export")(export)


def closure(facts: Annotated[Path, typer.Option("--facts", help="A scene file: a JSON "
                                                "object (entities and observed facts) or "
                                                "English fact sentences; - reads stdin.")],
            output_format: Annotated[ClosureFormat, typer.Option(
                "--format", help="Output format.")] = ClosureFormat.text,
            rules: RulesOpt = None, vocab: VocabOpt = None,
            extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Every atom the rules derive in a scene, each with one derivation."""
    from golsc_rules.closure import compile_program

    corpus = load_corpus_or_exit(rules, vocab, (), extend_rules, extend_vocab)
    scene = load_scene_or_exit(facts, corpus)
    try:
        engine = compile_program(corpus)
    except GolscError as exc:
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None  # the rules cannot be used: bad input
    result = engine.closure(scene)
    derivations = result.derivations()
    if output_format is ClosureFormat.json:
        typer.echo(json.dumps([_json(engine, d) for d in derivations], indent=2))
        return
    for d in derivations:
        typer.echo(str(d.atom))
        typer.echo(f"  by {d.rule_id}: {', '.join(map(str, d.premises))}")
        for a in d.absent:
            typer.echo(f"  unless (none known): {engine.exception_text(a)}")
    for f in result.defeats():  # what the priorities took away (docs/semantics.md)
        typer.echo(f"not derived: {f}")
        typer.echo(f"  {f.rule_id}'s premises: {', '.join(map(str, f.premises))}")
    typer.echo(f"{plural(len(derivations), 'derived atom')}")


def _json(engine, d) -> dict[str, object]:  # type: ignore[no-untyped-def]
    return {"atom": str(d.atom), "rule": d.rule_id, "premises": [str(p) for p in d.premises],
            "absent": [engine.exception_text(a) for a in d.absent]}


# The keys of golsc_rules.export.EXPORTERS (a test keeps them equal), listed in --help
# without importing the exporters for every command.
EXPORT_FORMATS = ("asp", "smtlib", "tptp")


def export(to: Annotated[str, typer.Option(
    "--to", metavar="|".join(EXPORT_FORMATS),
    help="Target language: asp (clingo), smtlib (SMT-LIB 2), tptp (TPTP FOF). With --facts, "
    "smtlib and tptp give the ground completion over the scene (docs/exports.md).")],
           rules: RulesOpt = None, vocab: VocabOpt = None,
           facts: Annotated[Optional[Path], typer.Option(
               "--facts", help="Also export this scene's facts.")] = None,
           extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Write the rules (and a scene) in another tool's language, to standard output."""
    from golsc_rules.export import EXPORTERS

    if to not in EXPORTERS:
        typer.echo(f"error: unknown export format {to!r}", err=True)
        typer.echo(f"  help: the formats are: {', '.join(sorted(EXPORTERS))}", err=True)
        raise typer.Exit(EXIT_USAGE)
    corpus = load_corpus_or_exit(rules, vocab, (), extend_rules, extend_vocab)
    scene = load_scene_or_exit(facts, corpus) if facts is not None else None
    try:
        text = EXPORTERS[to](corpus, scene)
    except GolscError as exc:
        print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None  # the vocabulary cannot be exported: bad input
    typer.echo(text, nl=False)
