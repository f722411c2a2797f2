"""The verdict cache of `golsc-rules prove` (golsc_rules/logic/cache.py) on small planted
corpora, and the verification details of issue 9: a second run decides nothing, an edit
re-decides only what depends on the edited rule, unknowns, identical reports with and without
the cache, the whole covering set of a redundant rule, the bound in the summary line, Z502
rendered like `lint --deep`."""

from __future__ import annotations

import math
from pathlib import Path

from conftest import block, invoke, write_corpus

from golsc_rules.ir.corpus import load_corpus
from golsc_rules.logic.cache import VerdictCache, open_cache
from golsc_rules.logic.checks import run_checks
from golsc_rules.logic.context import Options

BOUND = 2
# TS-001 and TS-002 conflict (must Stop / must Proceed); TS-003 stands apart (no exclusion
# is declared over Overtake).
STOP = block("TS-001", "forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x)")
GO = block("TS-002", "forall x, y. PathsCross(x, y) -> must Proceed(x)")
APART = block("TS-003", "forall x, y. Stopped(x) & InPathOf(y, x) -> must Overtake(x, y)")
GO_EDITED = block("TS-002", "forall x, y. PathsCross(x, y) & CanSee(y, x) -> must Proceed(x)")


def _corpus(root: Path, *rules: str):
    write_corpus(root, {"test.rules": "\n".join(rules)})
    corpus, diags = load_corpus([root / "rules"], [root / "vocab"])
    assert not [d for d in diags if d.severity.value == "error"], diags
    return corpus


def _run(corpus, folder: Path, options: Options = Options(bound=BOUND)):
    cache = open_cache(corpus.vocabulary, options.bound, options.timeout, options.rlimit, folder)
    assert cache is not None
    return run_checks(corpus, options=options, cache=cache), cache


def _shape(report, ordered: bool = True) -> list[object]:
    """A report without its timings (and, unless `ordered`, without the order of each
    finding's rules, which puts a changed rule first)."""
    def where(f):  # noqa: ANN001, ANN202
        pairs = tuple(zip(f.rules, f.spans))
        return pairs if ordered else tuple(sorted(pairs, key=lambda p: p[0]))
    return [(r.check, r.asked, r.notes, r.resolved,
             [(f.code, f.message, where(f), f.witness, f.verdict.status, f.verdict.bound)
              for f in (*r.findings, *r.unknown)]) for r in report.results]


def test_a_second_run_decides_nothing_anew(tmp_path):
    corpus = _corpus(tmp_path / "c", STOP, GO, APART)
    first, c1 = _run(corpus, tmp_path / "cache")
    second, c2 = _run(corpus, tmp_path / "cache")
    assert c1.stats.decided > 0 and c1.stats.hits == 0
    assert c2.stats.decided == 0 and c2.stats.hits == c1.stats.decided
    assert _shape(first) == _shape(second)
    assert [f.code for f in first.findings] == ["Z502"]


def test_an_edit_re_decides_only_what_depends_on_the_edited_rule(tmp_path):
    _run(_corpus(tmp_path / "c", STOP, GO, APART), tmp_path / "cache")
    edited = _corpus(tmp_path / "c", STOP, GO_EDITED, APART)
    report, cache = _run(edited, tmp_path / "cache")
    decided = cache.stats.items
    assert decided and cache.stats.hits > 0
    # the whole-corpus consistency, and only items about TS-002 (or its conflict pair)
    assert all(check == "consistency" or "TS-002" in name for check, name in decided), decided
    assert ("conflicts", "TS-001 / TS-002: exclusive must Stop(x), must Proceed(x)") in decided
    fresh = run_checks(edited, options=Options(bound=BOUND))
    assert _shape(report, ordered=False) == _shape(fresh, ordered=False)


def test_a_finding_is_located_at_the_rule_that_changed(tmp_path):
    _run(_corpus(tmp_path / "c", STOP, APART), tmp_path / "cache")
    corpus = _corpus(tmp_path / "c", STOP, APART, GO)
    report, _ = _run(corpus, tmp_path / "cache")
    (found,) = report.findings
    assert found.rules[0] == "TS-002"
    assert found.spans[0] == corpus.rule("TS-002").span


def test_an_rlimit_unknown_is_cached_as_unknown(tmp_path):
    corpus = _corpus(tmp_path / "c", STOP, GO)
    options = Options(bound=BOUND, timeout=math.inf, rlimit=300)
    first, _ = _run(corpus, tmp_path / "cache", options)
    second, again = _run(corpus, tmp_path / "cache", options)
    assert {f.check for f in first.findings if f.code == "Z506"} >= {"conflicts", "vacuity"}
    assert again.stats.decided == 0
    assert _shape(first) == _shape(second)


def test_a_wall_clock_unknown_is_not_cached(tmp_path):
    corpus = _corpus(tmp_path / "c", STOP)
    wall = VerdictCache(tmp_path, corpus.vocabulary, BOUND, 10.0, 0)
    wall.put("k", ("unknown", None), known=False)
    both = VerdictCache(tmp_path, corpus.vocabulary, BOUND, 10.0, 2000)
    both.put("k", ("unknown", None), known=False)
    alone = VerdictCache(tmp_path, corpus.vocabulary, BOUND, math.inf, 2000)
    alone.put("k", ("unknown", None), known=False)
    assert "k" not in wall.entries and "k" not in both.entries and "k" in alone.entries
    # the budget is part of the key: another budget reads none of these entries
    alone.save()
    assert VerdictCache(tmp_path, corpus.vocabulary, BOUND, math.inf, 4000).entries == {}
    assert "k" in VerdictCache(tmp_path, corpus.vocabulary, BOUND, math.inf, 2000).entries


def _cli(*args: str | Path) -> tuple[int, str]:
    r = invoke(*args)
    return r.code, r.stdout


def test_identical_reports_with_and_without_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GOLSC_RULES_CACHE_DIR", str(tmp_path / "cache"))
    root = write_corpus(tmp_path / "c", {"test.rules": "\n".join((STOP, GO, APART))})
    args = ("prove", "--rules", root / "rules", "--vocab", root / "vocab", "--bound", BOUND)
    off = _cli("--no-cache", *args)
    cold, warm = _cli(*args), _cli(*args)
    assert off == cold == warm
    assert off[0] == 1 and "Z502" in off[1]
    assert list((tmp_path / "cache").glob("prove-*.pickle"))


def test_z502_shows_severity_source_line_and_caret(tmp_path, monkeypatch):
    monkeypatch.setenv("GOLSC_RULES_CACHE_DIR", str(tmp_path / "cache"))
    root = write_corpus(tmp_path / "c", {"test.rules": "\n".join((STOP, GO))})
    code, out = _cli("prove", "--rules", root / "rules", "--vocab", root / "vocab",
                     "--bound", BOUND, "--check", "conflicts")
    lines = out.splitlines()
    head = next(i for i, line in enumerate(lines) if "Z502" in line)
    assert code == 1
    assert lines[head].startswith(f"{root / 'rules' / 'test.rules'}:1:1: Z502 error: rules ")
    assert lines[head + 1] == '   1 | rule TS-001 "test rule"'
    assert lines[head + 2] == "       " + "^" * len('rule TS-001 "test rule"')
    assert lines[-1] == "2 rules: failed"


def test_a_bounded_pass_says_its_bound_in_the_summary_line(tmp_path, monkeypatch):
    monkeypatch.setenv("GOLSC_RULES_CACHE_DIR", str(tmp_path / "cache"))
    root = write_corpus(tmp_path / "c", {"test.rules": "\n".join((STOP, APART))})
    args = ("prove", "--rules", root / "rules", "--vocab", root / "vocab", "--bound", BOUND)
    assert _cli(*args, "--check", "conflicts,vacuity")[1].splitlines()[-1] == \
        "2 rules: passed up to 2 entities"
    # consistency alone is not bounded by --bound (one entity of each sort)
    assert _cli(*args, "--check", "consistency")[1].splitlines()[-1] == "2 rules: passed"


# The issue's `A -> must Slow` and `must Slow -> must Signal` in the test vocabulary, and
# TS-012, which the two cover together (TS-011 is covered by TS-012 alone, a finding too).
CHAIN = (block("TS-010", "forall x. Stopped(x) -> must Stop(x)"),
         block("TS-011", "forall x, y. must Stop(x) & InPathOf(y, x) -> must Overtake(x, y)"),
         block("TS-012", "forall x, y. Stopped(x) & InPathOf(y, x) -> must Overtake(x, y)"))


def test_redundancy_names_every_rule_of_the_covering_set(tmp_path):
    corpus = _corpus(tmp_path / "c", *CHAIN)
    report = run_checks(corpus, ("redundancy",), Options(bound=BOUND))
    (found,) = [f for f in report.findings if f.rules[0] == "TS-012"]
    assert found.rules == ("TS-012", "TS-010", "TS-011"), found.message
    assert "TS-010 and TS-011 already conclude everything it concludes" in found.message
    assert dict(found.detail)["entailed_by"] == ["TS-010", "TS-011"]


def test_redundancy_of_a_chain_is_the_same_from_the_cache(tmp_path):
    corpus = _corpus(tmp_path / "c", *CHAIN)
    first, _ = _run(corpus, tmp_path / "cache")
    second, cache = _run(corpus, tmp_path / "cache")
    assert cache.stats.decided == 0 and _shape(first) == _shape(second)
