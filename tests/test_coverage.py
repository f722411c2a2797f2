"""The handbook coverage table (docs/coverage.md, golsc_rules.reference coverage)."""

from __future__ import annotations

from pathlib import Path

import pytest

from golsc_rules import reference
from golsc_rules.reference import CoverageMap, DigestRule, DigestSection

REPO = Path(__file__).resolve().parent.parent
DIGEST = reference.default_digest()
needs_digest = pytest.mark.skipif(not DIGEST.is_file(), reason=f"no handbook digest at {DIGEST}")
REGENERATE = "stale: run `python -m golsc_rules.reference coverage` and commit docs/coverage.md"


@needs_digest
def test_committed_coverage_table_is_current() -> None:
    committed = (REPO / "docs" / "coverage.md").read_text(encoding="utf-8")
    assert committed == reference.generated_coverage(), REGENERATE


@needs_digest
def test_the_digest_is_read_whole() -> None:
    sections = reference.parse_digest(DIGEST.read_text(encoding="utf-8"))
    assert len(sections) == 19
    assert sum(len(s.rules) for s in sections) == 337
    rw = sections[0]
    assert (rw.prefix, rw.rules[0].id, rw.rules[0].starred) == ("RW", "RW-001", True)
    assert rw.rules[2] == DigestRule("RW-003", "Right-of-way > general", False)


def test_a_section_with_a_missed_line_is_an_error() -> None:
    text = ("## 2. Roundabouts (RB) — 2 rules\n\n"
            "RB-001 ★ | Roundabout > entry | x enters → x MUST yield | — | [H24]\n")
    with pytest.raises(ValueError, match="RB: 1 rules read, 2 announced"):
        reference.parse_digest(text)


SECTIONS = (DigestSection("Roundabouts", "RB", (
    DigestRule("RB-001", "Roundabout > entry", True),
    DigestRule("RB-002", "Roundabout > exit", False),
    DigestRule("RB-003", "Roundabout > lanes", False),
    DigestRule("RB-004", "Roundabout > trucks", False))),)


def test_covering_rules_by_id_prefix_then_by_map() -> None:
    cmap = CoverageMap({"RB-002": ("RB-001",)}, {"RB-004": "a fact about trucks"})
    ids = ["RB-001", "RB-001b", "RB-003a"]
    assert reference.covering_rules("RB-001", ids, cmap) == ["RB-001", "RB-001b"]
    assert reference.covering_rules("RB-002", ids, cmap) == ["RB-001"]
    assert reference.covering_rules("RB-004", ids, cmap) == []
    page = reference.coverage_page(SECTIONS, ids, cmap)
    assert "| [RB Roundabouts](#rb) | 4 | 3 | 3 | 0 |" in page
    assert "| RB-004 | Roundabout > trucks |  | out of scope: a fact about trucks |" in page
    assert "| RB-001 ★ | Roundabout > entry | RB-001, RB-001b | covered |" in page


def test_missing_rules_are_counted_and_marked() -> None:
    page = reference.coverage_page(SECTIONS, ["RB-001"], CoverageMap({}, {}))
    assert "| **All** | 4 | 4 | 1 | 3 |" in page
    assert "| RB-003 | Roundabout > lanes |  | **missing** |" in page


def test_map_problems_are_reported() -> None:
    cmap = CoverageMap({"RB-009": ("RB-001",), "RB-002": ("RB-077",)}, {"RB-001": "none"})
    problems = reference.check_coverage_map(SECTIONS, ["RB-001", "XX-001"], cmap)
    assert problems == ["unknown digest id RB-009 in coverage.toml",
                        "RB-002: unknown corpus rule RB-077 in [also]",
                        "RB-001 is covered by RB-001 and listed out of scope",
                        "corpus rule XX-001 is named after no digest rule"]


def test_an_id_under_two_reasons_is_an_error(tmp_path: Path) -> None:
    path = tmp_path / "coverage.toml"
    path.write_text('[out_of_scope.a]\nreason = "A"\nids = ["RB-001"]\n'
                    '[out_of_scope.b]\nreason = "B"\nids = ["RB-001"]\n', encoding="utf-8")
    with pytest.raises(ValueError, match="RB-001 is out of scope twice"):
        reference.load_coverage_map(path)


def test_bundled_coverage_map_agrees_with_the_corpus() -> None:
    cmap = reference.load_coverage_map(REPO / "corpus" / "coverage.toml")
    assert "RW-001" in cmap.also and "PK-001" in cmap.out_of_scope
    assert not set(cmap.also) & set(cmap.out_of_scope)


def test_coverage_command_usage_error() -> None:
    with pytest.raises(SystemExit, match="usage:"):
        reference.main(["coverage", "a", "b"])


@needs_digest
def test_coverage_command_writes_the_page(tmp_path: Path,
                                          capsys: pytest.CaptureFixture[str]) -> None:
    reference.main(["coverage", str(tmp_path)])
    assert capsys.readouterr().out.strip() == str(tmp_path / "coverage.md")
    text = (tmp_path / "coverage.md").read_text(encoding="utf-8")
    assert text == (REPO / "docs" / "coverage.md").read_text(encoding="utf-8")
    assert "| RB-007 | Roundabout > signaling | RB-007 | covered |" in text
