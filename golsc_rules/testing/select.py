"""Which cases a `test` run takes: `-k PATTERN`, `--lf` (the cases that failed last time, kept
in the user cache folder), and the rules its coverage counts."""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

from golsc_rules.ir.cache import cache_dir, enabled
from golsc_rules.ir.cases import Case
from golsc_rules.ir.rules import Rule
from golsc_rules.testing.results import SuiteResult

LAST_FAILED = "lastfailed.json"  # in the cache folder: {"failed": [case ids]}


def matching(cases: Sequence[Case], pattern: str) -> list[Case]:
    """The cases whose id or title holds `pattern`, ignoring case (pytest's `-k WORD`)."""
    want = pattern.casefold()
    return [c for c in cases if want in c.id.casefold() or want in c.title.casefold()]


def last_failed_path() -> Path:
    return cache_dir() / LAST_FAILED


def read_last_failed() -> set[str]:
    """The ids that failed in the latest run (empty when unknown or unreadable)."""
    try:
        data = json.loads(last_failed_path().read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return set()
    found = data.get("failed") if isinstance(data, dict) else None
    return {str(x) for x in found} if isinstance(found, list) else set()


def only_last_failed(cases: Sequence[Case]) -> list[Case]:
    """The cases that failed last time; every case when none did (as pytest's `--lf`)."""
    failed = read_last_failed()
    chosen = [c for c in cases if c.id in failed]
    return chosen or list(cases)


def write_last_failed(result: SuiteResult, ran: Iterable[str]) -> None:
    """Remember the failures: the ids that ran and failed, plus the earlier failures that did
    not run this time (so `-k` or `-x` do not forget them). Not with the cache turned off;
    best effort: a read-only cache folder is not an error."""
    if not enabled():  # --no-cache / GOLSC_RULES_NO_CACHE: nothing is written
        return
    ran = set(ran)
    failed = {c.case_id for c in result.cases if not c.passed}
    kept = sorted((read_last_failed() - ran) | failed)
    path = last_failed_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"failed": kept}) + "\n", encoding="utf-8")
        tmp.replace(path)
    except OSError:
        pass


def coverage_rules(rules: Sequence[Rule], test_files: Sequence[Path]) -> list[str]:
    """The rules whose coverage a run of these test files measures: those of the rule files
    with the same stem (`tests/10-right-of-way.tests` -> `rules/10-right-of-way.rules`); all
    rules when no test file is given or none matches."""
    stems = {p.stem for p in test_files}
    own = [r.id for r in rules if r.span is not None and Path(r.span.path).stem in stems]
    return own or [r.id for r in rules]
