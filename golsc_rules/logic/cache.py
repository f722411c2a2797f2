"""A user-level cache of `prove` verdicts, one per check and rule (or rule pair), keyed by the
lowered clauses of the rules the verdict depends on (its dependency cone), the vocabulary's
content, the bound, the solver budget and the package's code fingerprint.

Only answers that do not depend on the machine are kept: sat and unsat always, unknown only
under a resource limit alone (`--rlimit` without `--timeout`); a wall-clock unknown is decided
again on the next run. The store also remembers each rule's text of the latest run, so that a
finding can be located at the rule that changed since.
"""

from __future__ import annotations

import hashlib
import math
import os
import pickle
import re
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from golsc_rules.ir.cache import cache_dir, code_fingerprint, enabled
from golsc_rules.ir.program import Program
from golsc_rules.ir.vocabulary import Vocabulary

_MAGIC = "golsc-rules verdict cache 1"
MAX_ENTRIES = 50_000  # [entries] the least recently used are dropped beyond this


@dataclass
class Stats:
    """What a run took from the cache and what it decided anew (items, not solver calls)."""

    hits: int = 0
    decided: int = 0
    by_check: dict[str, int] = field(default_factory=dict)  # decided anew, per check
    items: list[tuple[str, str]] = field(default_factory=list)  # (check, rule or pair)

    def count(self, check: str, names: Iterable[str]) -> None:
        for name in names:
            self.decided += 1
            self.by_check[check] = self.by_check.get(check, 0) + 1
            self.items.append((check, name))


class VerdictCache:
    """Entries of one salt (code, vocabulary, bound, budget) in one file under `folder`."""

    def __init__(self, folder: Path, vocab: Vocabulary, bound: int, timeout: float,
                 rlimit: int) -> None:
        self.salt = hashlib.sha256("|".join((
            _MAGIC, code_fingerprint(), vocabulary_text(vocab), str(bound), repr(timeout),
            str(rlimit))).encode()).hexdigest()
        self.path = folder / f"prove-{self.salt[:40]}.pickle"
        # an unknown is a verdict only when the budget is Z3's resource count alone
        self.keeps_unknown = rlimit > 0 and not math.isfinite(timeout)
        self.stats = Stats()
        self.entries: dict[str, Any] = {}
        # "file::rule id" -> hash of the rule's text, as of each file's latest run
        self.last_rules: dict[str, str] = {}
        self.rules: dict[str, tuple[str, str]] = {}  # rule id -> (its file::id, its hash)
        self._load()

    def get(self, key: str) -> Any | None:
        if key not in self.entries:
            return None
        self.stats.hits += 1
        value = self.entries.pop(key)
        self.entries[key] = value  # most recently used last
        return value

    def put(self, key: str, value: Any, known: bool = True) -> None:
        if known or self.keeps_unknown:
            self.entries[key] = value

    def changed(self) -> set[str]:
        """Rules new in their file or edited since the file's latest cached run."""
        return {r for r, (where, text) in self.rules.items()
                if self.last_rules.get(where) != text}

    def _load(self) -> None:
        try:
            with self.path.open("rb") as f:
                salt, entries, rules = pickle.load(f)
        except Exception:  # noqa: BLE001 - missing or damaged: start empty
            return
        if salt == self.salt and isinstance(entries, dict) and isinstance(rules, dict):
            self.entries, self.last_rules = entries, rules

    def save(self) -> None:
        """Write atomically; a cache that cannot be written is no error, only slower."""
        entries = dict(list(self.entries.items())[-MAX_ENTRIES:])
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
            fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=self.path.parent)
            try:
                with os.fdopen(fd, "wb") as out:
                    rules = {**self.last_rules, **dict(self.rules.values())}
                    pickle.dump((self.salt, entries, dict(list(rules.items())[-MAX_ENTRIES:])),
                                out, pickle.HIGHEST_PROTOCOL)
                os.replace(tmp, self.path)
            except BaseException:
                Path(tmp).unlink(missing_ok=True)
                raise
        except Exception:  # noqa: BLE001
            return


def open_cache(vocab: Vocabulary, bound: int, timeout: float, rlimit: int,
               folder: Path | None = None) -> VerdictCache | None:
    """The verdict cache in `folder` (default: the user cache folder), or None when caching is
    off (`--no-cache`, GOLSC_RULES_NO_CACHE)."""
    if folder is None:
        if not enabled():
            return None
        folder = cache_dir()
    return VerdictCache(folder, vocab, bound, timeout, rlimit)


def vocabulary_text(vocab: Vocabulary) -> str:
    """The vocabulary's content, without its file names, in a fixed order."""
    text = repr((list(vocab.sorts.items()), list(vocab.predicates.items()),
                 sorted(sorted(d) for d in vocab.disjoint), vocab.exclusions,
                 vocab.constraints))
    return re.sub(r"Span\([^)]*\)", "", text)  # where a declaration is does not matter


# ---- dependency cones ---------------------------------------------------------------------------
class Cones:
    """Each rule's text (its lowered clauses, auxiliaries and priorities; no file positions) and
    its cone: itself, the rules deriving a predicate its clauses read (positively or under an
    exception), the rules that defeat it by priority, and so on transitively."""

    def __init__(self, program: Program, priorities: Iterable[tuple[str, str]]) -> None:
        pairs = sorted(set(priorities))
        texts: dict[str, list[str]] = {}
        derivers: dict[str, set[str]] = {}
        reads: dict[str, set[str]] = {}
        for c in program.clauses:
            texts.setdefault(c.rule_id, []).append(repr(c))
            derivers.setdefault(c.head.name, set()).add(c.rule_id)
            reads.setdefault(c.rule_id, set()).update(x.name for x in c.body)
        for a in program.auxiliaries:
            texts.setdefault(a.rule_id, []).append(repr(a))
        for hi, lo in pairs:
            for r in (hi, lo):
                texts.setdefault(r, []).append(f"priority {hi} > {lo}")
        self.text = {r: "\n".join(t) for r, t in texts.items()}
        self.derivers = derivers
        self.heads = {r: {c.head.name for c in program.clauses if c.rule_id == r}
                      for r in self.text}
        self._deps = {r: {d for n in reads.get(r, ()) for d in derivers.get(n, ())}
                      | {hi for hi, lo in pairs if lo == r} for r in self.text}
        self._cone: dict[str, frozenset[str]] = {}

    def cone(self, rule_id: str) -> frozenset[str]:
        if rule_id not in self._cone:
            seen, todo = {rule_id}, [rule_id]
            while todo:
                for d in self._deps.get(todo.pop(), ()):
                    if d not in seen:
                        seen.add(d)
                        todo.append(d)
            self._cone[rule_id] = frozenset(seen)
        return self._cone[rule_id]

    def group(self, rule_id: str) -> frozenset[str]:
        """The rule and every rule that derives a predicate it derives (redundancy's unit)."""
        return frozenset({rule_id}.union(*(self.derivers.get(h, set())
                                           for h in self.heads.get(rule_id, ()))))

    def of(self, rule_ids: Iterable[str]) -> frozenset[str]:
        return frozenset().union(*(self.cone(r) for r in rule_ids))

    def key(self, check: str, rule_ids: Iterable[str], extra: str = "") -> str:
        """The key of a verdict about these rules: the texts of their cone."""
        h = hashlib.sha256(f"{check}\n{extra}\n".encode())
        for r in sorted(self.of(rule_ids)):
            h.update(f"{r}\n{self.text.get(r, '')}\n".encode())
        return h.hexdigest()
