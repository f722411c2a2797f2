"""Where the grammars and the bundled corpus live, installed or in a source checkout."""

from __future__ import annotations

from pathlib import Path

_PACKAGE = Path(__file__).resolve().parent


def _data_dir(name: str) -> Path:
    installed = _PACKAGE / "_data" / name
    if installed.is_dir():
        return installed
    return _PACKAGE.parent / name


def grammar_path(name: str) -> Path:
    """Path of a grammar file shipped with the package."""
    return _data_dir("grammar") / name


def corpus_dir() -> Path:
    """The bundled California corpus."""
    return _data_dir("corpus")
