"""A user-level cache of loaded corpora, so that a fresh command on unchanged files does not
parse the rules again: `cached` wraps `load_corpus`.

An entry is keyed by the contents of every rule, vocabulary and chapters file the load can
read (and the size and modification time of any other file under the folders given), the
paths as given, the working folder (diagnostics show paths relative to it), the package's
version and a hash of its own source and grammar files, so editing the code invalidates it.
Entries are written atomically; one that cannot be read is ignored and rewritten.
"""

from __future__ import annotations

import dataclasses
import functools
import gc
import hashlib
import os
import pickle
import sys
import tempfile
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from golsc_rules import __version__
from golsc_rules.errors import GolscError
from golsc_rules.resources import corpus_dir, grammar_path

if TYPE_CHECKING:
    from golsc_rules.errors import Diagnostic
    from golsc_rules.ir.corpus import Corpus

    Loaded = tuple[Corpus, list[Diagnostic]]

ENV_DISABLE = "GOLSC_RULES_NO_CACHE"
ENV_DIR = "GOLSC_RULES_CACHE_DIR"
MAX_ENTRIES = 32  # [entries] the oldest are removed beyond this
_MAGIC = b"golsc-rules corpus cache 1\n"
_CONTENT_SUFFIXES = (".rules", ".vocab")
_CHAPTERS = "handbook-chapters.txt"
_PACKAGE = Path(__file__).resolve().parent.parent

F = TypeVar("F", bound=Callable[..., Any])

# Set by the command line (`--no-cache`); `last` says what the latest load did, for --verbose.
_state: dict[str, Any] = {"enabled": True, "last": "off"}


def set_enabled(enabled: bool) -> None:
    """Turn the cache on or off for this process (GOLSC_RULES_NO_CACHE=1 also turns it off)."""
    _state["enabled"] = enabled


def enabled() -> bool:
    return bool(_state["enabled"]) and os.environ.get(ENV_DISABLE, "") in ("", "0")


def last_outcome() -> str:
    """What the latest load did: `hit`, `miss` (parsed and stored), `off` or `uncacheable`."""
    return str(_state["last"])


def cache_dir() -> Path:
    """GOLSC_RULES_CACHE_DIR, else the platform's user cache folder + golsc-rules."""
    given = os.environ.get(ENV_DIR)
    if given:
        return Path(given)
    if sys.platform == "win32":
        base = Path(os.environ.get("LOCALAPPDATA") or Path.home() / "AppData" / "Local")
    elif sys.platform == "darwin":
        base = Path.home() / "Library" / "Caches"
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "golsc-rules"


@functools.lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """A hash of the package's version, its Python sources and grammars, and the versions of
    Python and Lark: whatever could change what a load returns."""
    import lark

    h = hashlib.sha256(f"{__version__}|{sys.version}|{lark.__version__}".encode())
    grammars = grammar_path("x").parent
    for root in (_PACKAGE, grammars):
        for path in sorted(root.rglob("*")):
            if path.is_file() and path.suffix in (".py", ".lark"):
                h.update(path.relative_to(root).as_posix().encode())
                h.update(hashlib.sha256(path.read_bytes()).digest())
    return h.hexdigest()


def corpus_key(paths: list[Path] | None, vocab_paths: list[Path] | None) -> str | None:
    """The key of a load, or None when it cannot be made (a path missing or unreadable: the
    load itself reports it)."""
    h = hashlib.sha256(code_fingerprint().encode())
    h.update(repr((str(Path.cwd()), _given(paths), _given(vocab_paths))).encode())
    roots = [*(paths or [corpus_dir()]), *(vocab_paths or []), corpus_dir()]
    chapters = [p if p.is_dir() else p.parent for p in paths or [corpus_dir()]]
    try:
        for path, given in _files(roots):
            h.update(_signature(path, given))
        for folder in chapters:
            h.update(_signature(folder / _CHAPTERS, True))
    except OSError:
        return None
    return h.hexdigest()


def _given(paths: list[Path] | None) -> list[str] | None:
    return None if paths is None else [str(p) for p in paths]


def _files(roots: Iterable[Path]) -> list[tuple[Path, bool]]:
    """(file, read whole?) for the roots: a file given is read whole, as are the rule,
    vocabulary and chapters files below a folder; other files count by size and time."""
    out: dict[Path, bool] = {}
    for root in roots:
        if not root.exists():
            raise FileNotFoundError(root)
        if root.is_file():
            out[root] = True
            continue
        for folder, dirs, names in os.walk(root):
            hidden = any(part.startswith(".") or part == "__pycache__"
                         for part in Path(folder).relative_to(root).parts)
            dirs.sort()
            for name in sorted(names):
                content = name.endswith(_CONTENT_SUFFIXES) or name == _CHAPTERS
                if content or not hidden:
                    out.setdefault(Path(folder) / name, content)
    return sorted(out.items())


def _signature(path: Path, content: bool) -> bytes:
    if not path.exists():
        return f"{path}|absent\n".encode()
    if content:
        return f"{path}|".encode() + hashlib.sha256(path.read_bytes()).digest()
    st = path.stat()
    return f"{path}|{st.st_size}|{st.st_mtime_ns}\n".encode()


def cached(load: F) -> F:
    """Wrap `load_corpus(paths, vocab_paths)`: the same result, from the cache when it can."""

    @functools.wraps(load)
    def wrapper(paths: list[Path] | None = None, vocab_paths: list[Path] | None = None
                ) -> Loaded:
        if not enabled():
            _state["last"] = "off"
            return load(paths, vocab_paths)  # type: ignore[no-any-return]
        key = corpus_key(paths, vocab_paths)
        if key is None:
            _state["last"] = "uncacheable"
            return load(paths, vocab_paths)  # type: ignore[no-any-return]
        entry = cache_dir() / f"corpus-{key[:40]}.pickle"
        found = _read(entry, key)
        if found is not None:
            _state["last"] = "hit"
            return found
        result: Loaded = load(paths, vocab_paths)
        _write(entry, key, result)
        _state["last"] = "miss"
        return result

    return wrapper  # type: ignore[return-value]


def _read(entry: Path, key: str) -> Loaded | None:
    """The entry's result, or None when it is missing, corrupt, or of another key."""
    from golsc_rules.ir import corpus as corpus_module
    from golsc_rules.syntax.english import build_english

    try:
        data = entry.read_bytes()
        head = _MAGIC + key.encode() + b"\n"
        if not data.startswith(head):
            return None
        corpus, had_english, diags = _unpickle(data[len(head):])
        if not isinstance(corpus, corpus_module.Corpus) or not isinstance(diags, list):
            return None
        english = build_english(corpus.vocabulary) if had_english else None
    except GolscError:
        return None
    except Exception:  # noqa: BLE001 - any damage to an entry means: parse again
        return None
    try:
        os.utime(entry)  # kept as recently used, for _prune
    except OSError:
        pass
    return dataclasses.replace(corpus, english=english), diags


def _unpickle(data: bytes) -> Any:
    """pickle.loads without the cyclic collector, which would walk the fresh objects in vain
    (a third of the time)."""
    was = gc.isenabled()
    gc.disable()
    try:
        return pickle.loads(data)
    finally:
        if was:
            gc.enable()


def _write(entry: Path, key: str, result: Loaded) -> None:
    """Store atomically (a temporary file, then a rename); a cache that cannot be written is
    no error, only slower."""
    corpus, diags = result
    try:
        # the English parser is rebuilt from the vocabulary (Lark keeps its own cache of it)
        payload = pickle.dumps((dataclasses.replace(corpus, english=None),
                                corpus.english is not None, diags), pickle.HIGHEST_PROTOCOL)
        entry.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
        fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=entry.parent)
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(_MAGIC + key.encode() + b"\n" + payload)
            os.replace(tmp, entry)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        _prune(entry.parent)
    except Exception:  # noqa: BLE001 - unpicklable or unwritable: go on without the cache
        return


def _prune(folder: Path) -> None:
    entries = sorted(folder.glob("corpus-*.pickle"), key=lambda p: p.stat().st_mtime_ns,
                     reverse=True)
    for old in entries[MAX_ENTRIES:]:
        old.unlink(missing_ok=True)


def clear() -> int:
    """Remove every entry; the number removed."""
    folder = cache_dir()
    removed = 0
    for entry in folder.glob("corpus-*.pickle") if folder.is_dir() else ():
        entry.unlink(missing_ok=True)
        removed += 1
    return removed
