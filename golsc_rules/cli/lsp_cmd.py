"""`golsc-rules lsp`: run the editor server (Language Server Protocol, golsc_rules/lsp) on
standard input and output."""

from __future__ import annotations

from typing import Annotated

import typer

from golsc_rules.cli.common import EXIT_USAGE


def register(app: typer.Typer) -> None:
    """Add the `lsp` command."""
    app.command("lsp")(lsp)


def lsp(stdio: Annotated[bool, typer.Option(
        "--stdio", help="Talk over standard input and output (the default and only way; "
        "accepted because editors pass it).")] = True) -> None:
    """Run the language server for .rules, .vocab and .tests files: lint diagnostics as you
    type, hover, go to definition, completion, formatting. Configure your editor to start
    `golsc-rules lsp` (docs/cli.md, "Editor")."""
    try:
        from golsc_rules.lsp.server import serve
    except ImportError as exc:  # pygls is a base dependency; a broken install says so
        typer.echo(f"error: the editor server needs pygls: {exc}", err=True)
        typer.echo("  help: pip install 'pygls>=2'", err=True)
        raise typer.Exit(EXIT_USAGE) from None
    del stdio
    serve()
