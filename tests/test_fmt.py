"""The formatter: idempotent, keeps every comment and the rules' meaning, writes atomically."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
from hypothesis import given, note, settings

from conftest import CLEAN_RULES, run_cli
from golsc_rules.fmt import format_path, format_source, write_atomically
from golsc_rules.ir.corpus import find_files
from golsc_rules.resources import corpus_dir
from golsc_rules.syntax.fol import collect_comments, parse_rules_file
from golsc_rules.syntax.source import Source
from strategies import rule_files

UGLY = '''# file header

rule   TS-001
  "Yield to a pedestrian in your path"   # after the title
    fol forall x, y. Vehicle(x) & Pedestrian(y)
  & InPathOf(y, x) -> must Yield(x, y)
  source "H24"     # the digest
\thandbook "Pedestrians and crosswalks > Crosswalks"
  english "If x is a vehicle and a pedestrian y is in the path of x,
                then x must yield to y."
# between rules
rule TS-002 "Stop"
  handbook "Right-of-way and intersections > Stopping"
  fol forall x. Stopped(x) # inside the formula
      -> must Stop(x)
# at the end
'''


def fmt(text: str) -> str:
    return format_source(Source.of("f.rules", text))


def comment_texts(text: str) -> list[str]:
    return [c.text for c in collect_comments(Source.of("f", text))]


# ---- properties -------------------------------------------------------------------------------
@settings(max_examples=100)
@given(rule_files())
def test_fmt_is_idempotent_and_keeps_comments(text):
    note(text)
    once = fmt(text)
    note(once)
    assert fmt(once) == once
    assert comment_texts(once) == comment_texts(text)
    assert once.endswith("\n") and not once.endswith("\n\n")
    assert all(line == line.rstrip() for line in once.splitlines())


@settings(max_examples=100)
@given(rule_files())
def test_fmt_keeps_the_rules(text):
    before = parse_rules_file(Source.of("a", text))
    after = parse_rules_file(Source.of("b", fmt(text)))
    assert [r.rule_id for r in after.rules] == [r.rule_id for r in before.rules]
    assert [r.fol for r in after.rules] == [r.fol for r in before.rules]  # ASTs, spans ignored
    assert [[s.value for s in r.handbook + r.statutes + r.notes] for r in after.rules] == \
        [[s.value for s in r.handbook + r.statutes + r.notes] for r in before.rules]


CORPUS_FILES = find_files([corpus_dir()], ".rules")


@pytest.mark.parametrize("path", CORPUS_FILES, ids=[p.name for p in CORPUS_FILES])
def test_fmt_is_idempotent_on_the_bundled_corpus(path):
    res = format_path(path, path.name)
    assert fmt(res.formatted) == res.formatted
    assert comment_texts(res.formatted) == comment_texts(res.original)


# ---- examples ---------------------------------------------------------------------------------
def test_canonical_layout():
    out = fmt(UGLY)
    assert out == '''# file header
rule TS-001 "Yield to a pedestrian in your path"  # after the title
  handbook "Pedestrians and crosswalks > Crosswalks"
  source "H24"  # the digest
  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)
  english "If x is a vehicle and a pedestrian y is in the path of x, then x must yield to y."

# between rules
rule TS-002 "Stop"
  handbook "Right-of-way and intersections > Stopping"
  fol forall x. Stopped(x) -> must Stop(x)  # inside the formula

# at the end
'''
    assert fmt(out) == out


def test_every_comment_is_kept():
    assert comment_texts(fmt(UGLY)) == comment_texts(UGLY) == [
        "# file header", "# after the title", "# the digest", "# between rules",
        "# inside the formula", "# at the end"]


def test_a_comment_between_the_id_and_the_title_is_kept():
    text = 'rule TS-001 # why\n  "title"\n  fol forall x. A(x) -> must B(x)\n'
    out = fmt(text)
    assert comment_texts(out) == ["# why"] and fmt(out) == out


def test_long_formulas_are_wrapped():
    conds = " & ".join(f"Condition{i}(x)" for i in range(12))
    out = fmt(f'rule TS-001 "t"\n  fol forall x. {conds} -> must Stop(x) unless A(x) | B(x)\n')
    lines = out.splitlines()
    assert len(lines) > 3 and all(len(line) <= 100 for line in lines)
    assert all(line.startswith("        & ") or not line.startswith("        ")
               or line.lstrip().startswith(("->", "unless", "|")) for line in lines[2:])
    assert fmt(out) == out


# ---- the command ------------------------------------------------------------------------------
@pytest.fixture
def ugly_file(tmp_path: Path) -> Path:
    p = tmp_path / "ugly.rules"
    p.write_text(UGLY, encoding="utf-8")
    return p


def test_fmt_check_reports_and_changes_nothing(ugly_file):
    before = ugly_file.read_bytes()
    mtime = ugly_file.stat().st_mtime_ns
    r = run_cli("fmt", "--check", ugly_file)
    assert r.code == 1, r.output
    assert "would reformat" in r.stdout and "ugly.rules" in r.stdout
    assert ugly_file.read_bytes() == before and ugly_file.stat().st_mtime_ns == mtime
    assert "Traceback" not in r.output


def test_fmt_check_on_a_formatted_file_exits_0(tmp_path):
    p = tmp_path / "clean.rules"
    p.write_text(fmt(CLEAN_RULES), encoding="utf-8")
    r = run_cli("fmt", "--check", p)
    assert r.code == 0, r.output
    assert "0 files would be reformatted" in r.stdout


def test_fmt_writes_atomically_and_keeps_the_mode(ugly_file):
    os.chmod(ugly_file, 0o640)
    inode = ugly_file.stat().st_ino
    r = run_cli("fmt", ugly_file)
    assert r.code == 0, r.output
    assert "reformatted" in r.stdout
    assert ugly_file.read_text(encoding="utf-8") == fmt(UGLY)
    assert stat.S_IMODE(ugly_file.stat().st_mode) == 0o640
    assert ugly_file.stat().st_ino != inode  # replaced in one step, not rewritten in place
    assert sorted(p.name for p in ugly_file.parent.iterdir()) == ["ugly.rules"]
    again = run_cli("fmt", "--check", ugly_file)
    assert again.code == 0, again.output


def test_write_atomically_leaves_no_temporary_file_on_failure(tmp_path, monkeypatch):
    p = tmp_path / "a.rules"
    p.write_text("old\n", encoding="utf-8")

    def fail(*_args):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError):
        write_atomically(p, "new\n")
    assert p.read_text(encoding="utf-8") == "old\n"
    assert [q.name for q in tmp_path.iterdir()] == ["a.rules"]


def test_fmt_refuses_a_file_with_a_syntax_error(tmp_path):
    p = tmp_path / "broken.rules"
    data = b'rule TS-001 "t"\n  fol forall x. Stopped(x -> must Stop(x)\n'
    p.write_bytes(data)
    r = run_cli("fmt", p)
    assert r.code == 1, r.output
    assert "broken.rules:2:27" in r.stderr and "E100" in r.stderr
    assert p.read_bytes() == data
    assert "Traceback" not in r.output
    assert [q.name for q in tmp_path.iterdir()] == ["broken.rules"]


def test_fmt_of_a_folder_formats_each_file(tmp_path):
    (tmp_path / "a.rules").write_text(UGLY, encoding="utf-8")
    (tmp_path / "b.rules").write_text('rule TS-009 "x"\n  fol forall x. Stopped(x)->must Stop(x)\n',
                                      encoding="utf-8")
    (tmp_path / "bad.rules").write_text('rule TS-010 "x"\n  fol forall x.\n', encoding="utf-8")
    r = run_cli("fmt", tmp_path)
    assert r.code == 1, r.output
    assert "2 files reformatted, 0 unchanged, 1 could not be parsed" in r.stdout
    assert (tmp_path / "b.rules").read_text(encoding="utf-8") == (
        'rule TS-009 "x"\n  fol forall x. Stopped(x) -> must Stop(x)\n')
