"""`golsc-rules closure` (derived atoms of a scene, with derivations) and `golsc-rules export`."""

from __future__ import annotations

import json
from enum import Enum
from pathlib import Path
from typing import Annotated, Optional

import typer

from golsc_rules.errors import Diagnostic, GolscError, Severity

EXIT_CLEAN, EXIT_FINDINGS, EXIT_USAGE = 0, 1, 2


class ClosureFormat(str, Enum):
    text = "text"
    json = "json"


RulesOpt = Annotated[Optional[list[Path]], typer.Option(
    "--rules", help="Rule files or folders (default: the bundled corpus).", show_default=False)]
VocabOpt = Annotated[Optional[list[Path]], typer.Option(
    "--vocab", help="Vocabulary files or folders (default: those found with the rules, else the "
    "bundled vocabulary).", show_default=False)]


def register(app: typer.Typer) -> None:
    """Add the `closure` and `export` commands."""
    app.command("closure")(closure)
    app.command("export")(export)


def _print_diagnostics(diags: list[Diagnostic]) -> None:
    from golsc_rules.lint.render import render_text
    from golsc_rules.syntax.source import read_source

    cache: dict[str, object] = {}

    def lookup(path: str):  # type: ignore[no-untyped-def]
        if path not in cache:
            try:
                cache[path] = read_source(Path(path), path)
            except (GolscError, OSError):
                cache[path] = None
        return cache[path]

    typer.echo(render_text(diags, lookup), err=True)


def _corpus(rules: Optional[list[Path]], vocab: Optional[list[Path]]):  # type: ignore[no-untyped-def]
    from golsc_rules.ir.corpus import load_corpus

    try:
        corpus, diags = load_corpus(rules, vocab)
    except GolscError as exc:
        _print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_USAGE) from None
    errors = [d for d in diags if d.severity == Severity.ERROR]
    if errors:
        typer.echo(f"error: the rules have {len(errors)} errors; run `golsc-rules lint` to see "
                   "them", err=True)
        raise typer.Exit(EXIT_FINDINGS)
    return corpus


def _scene(path: Path, corpus):  # type: ignore[no-untyped-def]
    from golsc_rules.ir.corpus import display_path
    from golsc_rules.ir.scene import load_scene

    scene, diags = load_scene(path, corpus.vocabulary, display_path(path))
    if scene is None:
        _print_diagnostics(diags or [])
        raise typer.Exit(EXIT_USAGE)
    return scene


def closure(facts: Annotated[Path, typer.Option("--facts", help="A scene file (JSON): "
                                                "entities and observed facts.")],
            output_format: Annotated[ClosureFormat, typer.Option(
                "--format", help="Output format.")] = ClosureFormat.text,
            rules: RulesOpt = None, vocab: VocabOpt = None) -> None:
    """Every atom the rules derive in a scene, each with one derivation."""
    from golsc_rules.closure import compile_program

    corpus = _corpus(rules, vocab)
    scene = _scene(facts, corpus)
    try:
        engine = compile_program(corpus)
    except GolscError as exc:
        _print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_FINDINGS) from None
    derivations = engine.closure(scene).derivations()
    if output_format is ClosureFormat.json:
        typer.echo(json.dumps([_json(engine, d) for d in derivations], indent=2))
        return
    for d in derivations:
        typer.echo(str(d.atom))
        typer.echo(f"  by {d.rule_id}: {', '.join(map(str, d.premises))}")
        for a in d.absent:
            typer.echo(f"  unless (none known): {engine.exception_text(a)}")
    typer.echo(f"{len(derivations)} derived atom{'s' if len(derivations) != 1 else ''}")


def _json(engine, d) -> dict[str, object]:  # type: ignore[no-untyped-def]
    return {"atom": str(d.atom), "rule": d.rule_id, "premises": [str(p) for p in d.premises],
            "absent": [engine.exception_text(a) for a in d.absent]}


def export(to: Annotated[str, typer.Option(
    "--to", help="Target language: asp (clingo), smtlib (SMT-LIB 2), tptp (TPTP FOF). With "
    "--facts, smtlib and tptp give the ground completion over the scene (docs/exports.md).")],
           rules: RulesOpt = None, vocab: VocabOpt = None,
           facts: Annotated[Optional[Path], typer.Option(
               "--facts", help="Also export this scene's facts.")] = None) -> None:
    """Write the rules (and a scene) in another tool's language, to standard output."""
    from golsc_rules.export import EXPORTERS

    if to not in EXPORTERS:
        typer.echo(f"error: unknown export format {to!r}", err=True)
        typer.echo(f"  help: the formats are: {', '.join(sorted(EXPORTERS))}", err=True)
        raise typer.Exit(EXIT_USAGE)
    corpus = _corpus(rules, vocab)
    scene = _scene(facts, corpus) if facts is not None else None
    try:
        text = EXPORTERS[to](corpus, scene)
    except GolscError as exc:
        _print_diagnostics(exc.diagnostics)
        raise typer.Exit(EXIT_FINDINGS) from None
    typer.echo(text, nl=False)
