"""Project configuration, found like ruff finds its own: a `golsc-rules.toml`, or a
`[tool.golsc-rules]` table in `pyproject.toml`, in the working folder or the nearest folder
above it; the defaults (the bundled corpus) when there is none. Reading only, no printing."""

from __future__ import annotations

import difflib
import fnmatch
import math
import os
import re
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from golsc_rules.errors import GolscError, Span, error
from golsc_rules.syntax.source import Source, read_source

CONFIG_FILE = "golsc-rules.toml"
PYPROJECT = "pyproject.toml"
TABLE = ("tool", "golsc-rules")
CODE = "E160"


@dataclass(frozen=True)
class Config:
    """The settings of one configuration file; paths are absolute (relative ones are read
    against the file's folder). `path` is None when no file was found: every default."""

    path: Path | None = None
    corpus: tuple[Path, ...] | None = None
    vocabulary: tuple[Path, ...] | None = None
    extend_corpus: tuple[Path, ...] = ()
    extend_vocabulary: tuple[Path, ...] = ()
    bound: int | None = None
    timeout: float | None = None
    rlimit: int | None = None
    select: tuple[str, ...] | None = None
    ignore: tuple[str, ...] | None = None
    per_file_ignores: tuple[tuple[str, tuple[str, ...]], ...] = ()

    @property
    def root(self) -> Path:
        """The folder that relative paths and per-file-ignores globs are read against."""
        return self.path.parent if self.path is not None else Path.cwd()

    def ignored(self, code: str, path: str | None) -> bool:
        """Is `code` ignored in the file at `path` (as shown in a diagnostic) by a
        per-file-ignores entry? A glob matches the path relative to the config's folder, or
        the file's name."""
        if path is None or not self.per_file_ignores:
            return False
        full = (Path.cwd() / path).resolve()
        try:
            rel = full.relative_to(self.root.resolve()).as_posix()
        except ValueError:
            rel = full.as_posix()
        return any(code.startswith(prefix) for glob, codes in self.per_file_ignores
                   if fnmatch.fnmatchcase(rel, glob) or fnmatch.fnmatchcase(full.name, glob)
                   for prefix in codes)


_Reader = Callable[["_Place", Any], Any]


@dataclass(frozen=True)
class _Place:
    """Where a key sits in the file, for located errors."""

    src: Source
    base: Path  # the config file's folder
    key: str
    offset: int

    def span(self, needle: str | None = None) -> Span:
        at = self.offset
        if needle is not None:
            found = self.src.text.find(needle, self.offset)
            at = found if found >= 0 else at
        width = len(needle) if needle is not None else len(self.key)
        return self.src.span(at, at + width)

    def fail(self, message: str, help_: str, needle: str | None = None) -> GolscError:
        return GolscError(error(CODE, message, self.span(needle), help_))


def _paths(place: _Place, value: Any) -> tuple[Path, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise place.fail(f"`{place.key}` must be a list of paths",
                         f'write `{place.key} = ["rules/", "more.rules"]`')
    out: list[Path] = []
    for v in value:
        path = place.base / v
        if not path.exists():
            raise place.fail(f"`{place.key}`: no such file or folder: {v}",
                             f"paths are read against the folder of {place.src.path}",
                             needle=f'"{v}"' if f'"{v}"' in place.src.text else v)
        out.append(path)
    return tuple(out)


def _count(place: _Place, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise place.fail(f"`{place.key}` must be a whole number of at least 1",
                         f"write `{place.key} = 4`")
    return value


def _seconds(place: _Place, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
            or math.isnan(value):
        raise place.fail(f"`{place.key}` must be a positive number of seconds",
                         f"write `{place.key} = 10`")
    return float(value)


def _codes(place: _Place, value: Any) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise place.fail(f"`{place.key}` must be a list of lint codes or prefixes",
                         f'write `{place.key} = ["V2", "Q303"]`')
    _known_codes(place, value)
    return tuple(value)


def _known_codes(place: _Place, codes: list[str]) -> None:
    from golsc_rules.lint.registry import unknown_selectors

    bad = unknown_selectors(codes)
    if bad:
        raise place.fail(f"unknown lint code or prefix: {', '.join(bad)}",
                         "`golsc-rules rules` lists the codes", needle=f'"{bad[0]}"')


def _per_file(place: _Place, value: Any) -> tuple[tuple[str, tuple[str, ...]], ...]:
    if not isinstance(value, dict) or not all(
            isinstance(v, list) and all(isinstance(c, str) for c in v) for v in value.values()):
        raise place.fail("`per-file-ignores` must map globs to lists of codes",
                         'write `per-file-ignores = { "drafts/*.rules" = ["C5"] }`')
    for codes in value.values():
        _known_codes(place, codes)
    return tuple((glob, tuple(codes)) for glob, codes in value.items())


# setting -> (field of Config, reader that checks and converts its value)
_KEYS: dict[str, tuple[str, _Reader]] = {
    "corpus": ("corpus", _paths),
    "vocabulary": ("vocabulary", _paths),
    "extend-corpus": ("extend_corpus", _paths),
    "extend-vocabulary": ("extend_vocabulary", _paths),
    "bound": ("bound", _count),
    "timeout": ("timeout", _seconds),
    "rlimit": ("rlimit", _count),
    "select": ("select", _codes),
    "ignore": ("ignore", _codes),
    "per-file-ignores": ("per_file_ignores", _per_file),
}


def find_config(start: Path | None = None) -> Path | None:
    """The configuration file that applies in `start` (default: the working folder): in the
    first folder, going up, that holds a golsc-rules.toml or a pyproject.toml with a
    [tool.golsc-rules] table; golsc-rules.toml wins when a folder holds both."""
    folder = (start or Path.cwd()).resolve()
    for candidate in (folder, *folder.parents):
        own = candidate / CONFIG_FILE
        if own.is_file():
            return own
        pyproject = candidate / PYPROJECT
        if pyproject.is_file() and _has_table(pyproject):
            return pyproject
    return None


def _has_table(path: Path) -> bool:
    """Does the pyproject.toml hold a [tool.golsc-rules] table? Files that do not mention it
    are not parsed, so an unrelated broken pyproject.toml is passed over."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    if "golsc-rules" not in text:
        return False
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return True  # it means to configure us: load_config reports the syntax error
    return isinstance(data.get("tool"), dict) and "golsc-rules" in data["tool"]


def discover(start: Path | None = None) -> Config:
    """The configuration found from `start` upwards, or the defaults."""
    path = find_config(start)
    return load_config(path) if path is not None else Config()


def load_config(path: Path) -> Config:
    """Read and check one configuration file; every mistake raises a GolscError located at
    the key (E160)."""
    from golsc_rules.ir.corpus import display_path

    src = read_source(path, display_path(path))
    data = _parse(src)
    in_pyproject = path.name == PYPROJECT
    table: Any = data
    if in_pyproject:
        table = data.get("tool", {}).get("golsc-rules") if isinstance(data.get("tool"), dict) \
            else None
        if table is None:
            raise GolscError(error(CODE, f"{path.name} has no [tool.golsc-rules] table",
                                   src.span(0, 0), "add the table, or name a golsc-rules.toml"))
    start, end = _table_region(src.text, TABLE if in_pyproject else ())
    if not isinstance(table, dict):
        raise GolscError(error(CODE, "`tool.golsc-rules` must be a table", src.span(start, start),
                               "write the settings under a `[tool.golsc-rules]` header"))
    values: dict[str, Any] = {"path": path.resolve()}
    for key, value in table.items():
        place = _Place(src, path.resolve().parent, key, _key_offset(src.text, start, end, key))
        if key not in _KEYS:
            raise place.fail(f"unknown setting `{key}`", _suggest(key, in_pyproject))
        field, read = _KEYS[key]
        values[field] = read(place, value)
    return Config(**values)


def _parse(src: Source) -> dict[str, Any]:
    try:
        return tomllib.loads(src.text)
    except tomllib.TOMLDecodeError as exc:
        message = str(exc)
        m = re.search(r"\(at line (\d+), column (\d+)\)", message)
        line, col = (int(m.group(1)), int(m.group(2))) if m else (1, 1)
        if m is None and "end of document" in message:
            line = src.text.count("\n") + 1
            col = len(src.line_text(line)) + 1
        at = _offset(src, line, col)
        text = re.sub(r"\s*\(at [^)]*\)$", "", message)
        raise GolscError(error(CODE, f"invalid TOML: {text}", src.span(at, at),
                               "see https://toml.io for the syntax")) from None


def _offset(src: Source, line: int, col: int) -> int:
    lines = src.text.split("\n")
    line = max(1, min(line, len(lines)))
    return sum(len(x) + 1 for x in lines[:line - 1]) + max(0, min(col - 1, len(lines[line - 1])))


_HEADER = re.compile(r"^[ \t]*\[(?!\[)[ \t]*([^\]\n]*?)[ \t]*\][ \t]*(?:#.*)?$", re.MULTILINE)


def _dotted(name: str) -> tuple[str, ...]:
    return tuple(part.strip().strip("\"'") for part in name.split("."))


def _table_region(text: str, table: tuple[str, ...]) -> tuple[int, int]:
    """The character range of a table's own lines: after its header up to the next header
    (the whole top part of the file for the root table)."""
    headers = list(_HEADER.finditer(text))
    if not table:
        return 0, headers[0].start() if headers else len(text)
    for i, h in enumerate(headers):
        if _dotted(h.group(1)) == table:
            nxt = next((g.start() for g in headers[i + 1:]
                        if _dotted(g.group(1))[:len(table)] != table), len(text))
            return h.end(), nxt
    return 0, len(text)


def _key_offset(text: str, start: int, end: int, key: str) -> int:
    """Where `key = ...` (bare or quoted) is written in the range; else the range's start."""
    quoted = rf"(?:{re.escape(key)}|\"{re.escape(key)}\"|'{re.escape(key)}')"
    m = re.compile(rf"^[ \t]*{quoted}[ \t]*=", re.MULTILINE).search(text, start, end)
    if m is None:  # a sub-table header: [tool.golsc-rules.per-file-ignores]
        m = re.compile(rf"^[ \t]*\[[^\]\n]*\.?{quoted}[ \t]*\]", re.MULTILINE).search(text, start)
    if m is None:
        return start
    return m.start() + len(m.group(0)) - len(m.group(0).lstrip())


def _suggest(key: str, in_pyproject: bool) -> str:
    if key == "tool" and not in_pyproject:
        return f"{CONFIG_FILE} holds the settings at its top level, without a table header"
    near = difflib.get_close_matches(key.replace("_", "-"), list(_KEYS), n=1, cutoff=0.6)
    if near:
        return f"did you mean `{near[0]}`?"
    return f"the settings are: {', '.join(_KEYS)}"


@dataclass(frozen=True)
class CorpusChoice:
    """Which rule and vocabulary files a command reads (`load_corpus`'s arguments), and why."""

    rules: tuple[Path, ...] | None  # None: the bundled corpus
    vocab: tuple[Path, ...] | None  # None: those found with the rules, else the bundled ones
    bundled: bool  # the bundled rules are part of it
    origin: str  # one line for --verbose

    def rule_paths(self) -> list[Path] | None:
        return list(self.rules) if self.rules is not None else None

    def vocab_paths(self) -> list[Path] | None:
        return list(self.vocab) if self.vocab is not None else None


def choose_corpus(config: Config, rules: list[Path] | None = None,
                  vocab: list[Path] | None = None, extend_rules: list[Path] | None = None,
                  extend_vocab: list[Path] | None = None) -> CorpusChoice:
    """The corpus of a command: the command line's `--rules`/`--vocab` replace the config's
    corpus and vocabulary (with their extend- lists); `--extend-rules`/`--extend-vocab` add to
    whatever the config gives; the bundled corpus when nothing names one."""
    from golsc_rules.ir.corpus import find_files
    from golsc_rules.resources import corpus_dir

    base = list(rules) if rules else (list(config.corpus) if config.corpus else None)
    extra = [*(extend_rules or []), *(() if rules else config.extend_corpus)]
    rule_list = [*(base or [corpus_dir()]), *extra] if base is not None or extra else None
    vbase = list(vocab) if vocab else (list(config.vocabulary) if config.vocabulary else None)
    vextra = [*(extend_vocab or []), *(() if vocab else config.extend_vocabulary)]
    vgiven = vbase
    if vextra and vbase is None:  # what load_corpus would have used, then the additions
        vbase = find_files(rule_list or [corpus_dir()], ".vocab") or [corpus_dir()]
    vocab_list = [*(vbase or []), *vextra] if vbase is not None or vextra else None
    bundled = rule_list is None or any(_same(p, corpus_dir()) for p in rule_list)
    origin = (f"rules: {_names(base, 'the bundled corpus', extra)}; vocabulary: "
              f"{_names(vgiven, 'with the rules', vextra)}; config: {describe(config)}")
    return CorpusChoice(tuple(rule_list) if rule_list is not None else None,
                        tuple(vocab_list) if vocab_list is not None else None, bundled, origin)


def _same(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except OSError:
        return False


def _names(base: list[Path] | None, default: str, extra: list[Path]) -> str:
    from golsc_rules.ir.corpus import display_path
    from golsc_rules.resources import corpus_dir

    def name(p: Path) -> str:
        return "the bundled corpus" if _same(p, corpus_dir()) else display_path(p)

    shown = [name(p) for p in base] if base else [default]
    if len(shown) > 4:
        shown = [*shown[:3], f"{len(shown) - 3} more"]
    return " + ".join([", ".join(shown), *(name(p) for p in extra)])


def describe(config: Config) -> str:
    """The config file as the user should see it, or `no config file`."""
    if config.path is None:
        return "no config file"
    try:
        rel = os.path.relpath(config.path, Path.cwd())
    except ValueError:
        rel = str(config.path)
    return rel if not rel.startswith("..") else str(config.path)
