"""Bad input through the installed command: exit 1 or 2, a located message, never a traceback."""

from __future__ import annotations

import random
import re
import time
from pathlib import Path

import pytest

from conftest import run_cli, write_corpus

H = 'rule TS-009 "t"\n  handbook "Pedestrians and crosswalks > X"\n'


def check(r, code: int, pattern: str) -> None:
    """Exit code, a message matching `pattern` on stdout or stderr, and no traceback."""
    assert r.code == code, r.output
    assert re.search(pattern, r.output), r.output
    assert "Traceback" not in r.output and "internal error:" not in r.output, r.output


@pytest.fixture
def corpus(tmp_path: Path) -> Path:
    return write_corpus(tmp_path / "c", {})


def lint_file(corpus: Path, name: str, data: bytes):
    path = corpus / "rules" / name
    path.write_bytes(data)
    start = time.monotonic()
    r = run_cli("lint", path, "--vocab", corpus / "vocab", cwd=corpus)
    assert time.monotonic() - start < 60
    return r


def test_empty_file(corpus):
    r = lint_file(corpus, "empty.rules", b"")
    check(r, 1, r"rules/empty\.rules:1:1: E103 error: file is empty")


def test_whitespace_only_file(corpus):
    r = lint_file(corpus, "blank.rules", b"  \n\n\t\n")
    check(r, 1, r"blank\.rules:1:1: E103")


def test_binary_garbage(corpus):
    rng = random.Random(7)
    data = bytes(rng.randrange(256) for _ in range(3000)) + b"\x00" + bytes(range(256))
    r = lint_file(corpus, "garbage.rules", data)
    check(r, 1, r"garbage\.rules:\d+:\d+: E10[12] error")


def test_nul_byte_is_located(corpus):
    r = lint_file(corpus, "nul.rules", b'rule TS-001 "t"\n  note "a\x00b"\n')
    check(r, 1, r"nul\.rules:2:10: E102 error: file is binary")


def test_non_utf8(corpus):
    r = lint_file(corpus, "latin.rules", b"\xff\xfe rule")
    check(r, 1, r"latin\.rules:1:1: E101 error: file is not valid UTF-8: byte 0xff at offset 0")


def test_non_utf8_later_in_the_file(corpus):
    r = lint_file(corpus, "latin2.rules", H.encode() + b'  note "caf\xe9"\n')
    check(r, 1, r"latin2\.rules:3:12: E101")


def test_ten_thousand_nested_parentheses(corpus):
    formula = "(" * 10_000 + "Stopped(x)" + ")" * 10_000
    r = lint_file(corpus, "deep.rules", (H + f"  fol forall x. {formula} -> must Stop(x)\n").encode())
    check(r, 1, r"deep\.rules:3:81: E104 error: parentheses nested more than 64 deep")


def test_deep_parentheses_in_english(corpus):
    sentence = "If " + "(" * 10_000 + "x is stopped" + ")" * 10_000 + ", then x must stop."
    r = lint_file(corpus, "deep-en.rules", (H + f'  english "{sentence}"\n').encode())
    check(r, 1, r"deep-en\.rules:\d+:\d+: E104")


def test_ten_megabyte_file(corpus):
    data = (H + '  note "' + "a" * (10 * 1024 * 1024) + '"\n').encode()
    r = lint_file(corpus, "big.rules", data)
    check(r, 1, r"big\.rules:1:1: E105 error: file is too large")


def test_unterminated_string(corpus):
    r = lint_file(corpus, "unterminated.rules", (H + '  note "abc\n').encode())
    check(r, 1, r"unterminated\.rules:3:8: E106 error: unterminated string")


def test_unknown_handbook_chapter(corpus):
    r = lint_file(corpus, "chapter.rules", b'rule TS-009 "t"\n  handbook "Nowhere > X"\n'
                                           b"  fol forall x. Stopped(x) -> must Stop(x)\n")
    check(r, 1, r"chapter\.rules:2:12: R405 error: unknown handbook chapter 'Nowhere'")


def test_missing_path(tmp_path):
    r = run_cli("lint", tmp_path / "nope.rules")
    check(r, 2, r"E110 error: no such file or folder: .*nope\.rules")


def test_missing_vocab_path(tmp_path):
    root = write_corpus(tmp_path / "c")
    r = run_cli("lint", root, "--vocab", root / "nope")
    check(r, 2, r"E110 error: no such file or folder: .*nope")


def test_unknown_select_code(corpus):
    r = run_cli("lint", "--select", "Z999", corpus)
    check(r, 2, r"unknown lint code or prefix: Z999")


def test_unknown_ignore_code(corpus):
    r = run_cli("lint", "--ignore", "V2,QQ", corpus)
    check(r, 2, r"unknown lint code or prefix: QQ")


def test_directory_with_no_rules(tmp_path):
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "README.txt").write_text("no rules here\n", encoding="utf-8")
    r = run_cli("lint", tmp_path / "empty")
    check(r, 2, r"E110 error: no \.rules files found in .*empty")


def test_fmt_of_a_directory_with_no_rules(tmp_path):
    r = run_cli("fmt", tmp_path)
    check(r, 2, r"E110 error: no \.rules files found")


def test_fmt_of_a_missing_path(tmp_path):
    r = run_cli("fmt", tmp_path / "nope.rules")
    check(r, 2, r"no such file or folder")


@pytest.mark.parametrize("name,data,pattern", [
    ("bin.rules", b"rule\x00", r"bin\.rules:1:5: E102"),
    ("latin.rules", b"\xff\xfe rule", r"latin\.rules:1:1: E101"),
    ("deep.rules", b'rule TS-001 "t"\n  fol forall x. ' + b"(" * 10_000, r"deep\.rules:2:81: E104"),
    ("unterminated.rules", b'rule TS-001 "t', r"unterminated\.rules:1:13: E106"),
])
def test_fmt_refuses_bad_files_and_leaves_them_alone(tmp_path, name, data, pattern):
    p = tmp_path / name
    p.write_bytes(data)
    r = run_cli("fmt", p)
    check(r, 1, pattern)
    assert p.read_bytes() == data


def test_broken_vocabulary(tmp_path):
    root = write_corpus(tmp_path / "c", vocab='sort a "a"\nobservable P(a\n')
    r = run_cli("lint", root)
    check(r, 1, r"vocab/test\.vocab:3:1: E100 error: syntax error in vocabulary file")


def test_show_with_a_bad_corpus(corpus):
    (corpus / "rules" / "bad.rules").write_bytes(b"\xff")
    r = run_cli("show", "TS-001", "--rules", corpus)
    assert r.code in (1, 2) and "Traceback" not in r.output
    assert "lint" in r.stderr
