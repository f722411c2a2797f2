"""Project configuration (golsc_rules/config.py), extending the bundled corpus, and the corpus
load cache (golsc_rules/ir/cache.py): issue 9, "Which corpus, and adding to it"."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, block, invoke, write_corpus
from golsc_rules.config import Config, choose_corpus, discover, find_config, load_config
from golsc_rules.errors import GolscError
from golsc_rules.ir import cache
from golsc_rules.ir.corpus import load_corpus
from golsc_rules.resources import corpus_dir

# A rule over the test vocabulary (conftest) whose duty excludes TS-002's (must Stop).
GO = block("TS-900", "forall x, y. PathsCross(x, y) -> must Proceed(x)")
# A rule over the bundled vocabulary whose duty excludes a corpus rule's (pedestrians yield).
PEDESTRIAN_YIELDS = '''rule EX-902 "A pedestrian outside a crosswalk yields to a close vehicle"
  handbook "Pedestrians and crosswalks > Crossing outside a crosswalk"
  fol forall x, y. Pedestrian(x) & ~InCrosswalk(x) & Vehicle(y) & Hazard(y, x)
        -> must Yield(x, y)
'''
TYPO = '''rule EX-903 "Yield to a pedestrian in your path"
  handbook "Pedestrians and crosswalks > Crosswalks"
  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOff(y, x) -> must Yield(x, y)
'''


@pytest.fixture(scope="module")
def cache_root(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(autouse=True)
def own_cache(cache_root: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """Every test here uses a cache folder of its own module, never the user's."""
    monkeypatch.setenv(cache.ENV_DIR, str(cache_root))
    monkeypatch.delenv(cache.ENV_DISABLE, raising=False)
    cache.set_enabled(True)  # a `--no-cache` run in this process turns it off until the next run
    return cache_root


cli = invoke


# ---- discovery ------------------------------------------------------------------------------
def test_discovery_goes_up_from_the_working_folder(tmp_path, monkeypatch):
    (tmp_path / "golsc-rules.toml").write_text("bound = 3\n", encoding="utf-8")
    deep = tmp_path / "a" / "b"
    deep.mkdir(parents=True)
    monkeypatch.chdir(deep)
    assert find_config() == tmp_path / "golsc-rules.toml"
    assert discover().bound == 3


def test_a_pyproject_without_the_table_does_not_count(tmp_path, monkeypatch):
    (tmp_path / "golsc-rules.toml").write_text("rlimit = 500\n", encoding="utf-8")
    inner = tmp_path / "inner"
    inner.mkdir()
    (inner / "pyproject.toml").write_text('[project]\nname = "x"\n[tool.ruff]\n',
                                          encoding="utf-8")
    monkeypatch.chdir(inner)
    assert find_config() == tmp_path / "golsc-rules.toml"
    (inner / "pyproject.toml").write_text('[project]\nname = "x"\n[tool.golsc-rules]\n'
                                          "rlimit = 7\n", encoding="utf-8")
    assert discover() == Config(path=(inner / "pyproject.toml").resolve(), rlimit=7)


def test_golsc_rules_toml_wins_over_pyproject_in_one_folder(tmp_path):
    (tmp_path / "pyproject.toml").write_text("[tool.golsc-rules]\nbound = 2\n", encoding="utf-8")
    (tmp_path / "golsc-rules.toml").write_text("bound = 5\n", encoding="utf-8")
    assert find_config(tmp_path) == tmp_path / "golsc-rules.toml"
    assert discover(tmp_path).bound == 5


def test_paths_are_read_against_the_config_file(tmp_path, monkeypatch):
    write_corpus(tmp_path / "c")
    (tmp_path / "golsc-rules.toml").write_text(
        'corpus = ["c/rules"]\nvocabulary = ["c/vocab"]\nextend-corpus = ["c/rules/clean.rules"]\n'
        'per-file-ignores = { "c/rules/*.rules" = ["R4"] }\n', encoding="utf-8")
    elsewhere = tmp_path / "x"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    config = discover()
    assert config.corpus == (tmp_path / "c" / "rules",)
    assert config.vocabulary == (tmp_path / "c" / "vocab",)
    assert config.ignored("R401", str(tmp_path / "c" / "rules" / "clean.rules"))
    assert not config.ignored("V201", str(tmp_path / "c" / "rules" / "clean.rules"))
    assert not config.ignored("R401", str(tmp_path / "other.rules"))


# ---- located errors ---------------------------------------------------------------------------
@pytest.mark.parametrize(("text", "line", "col", "message", "help_"), [
    ("[project]\nname = 'x'\n\n[tool.golsc-rules]\nbound = 3\nbonud = 4\n", 6, 1,
     "unknown setting `bonud`", "did you mean `bound`?"),
    ("[tool.golsc-rules]\n  timeout = \"10\"\n", 2, 3,
     "`timeout` must be a positive number of seconds", "write `timeout = 10`"),
    ("[tool.golsc-rules]\nbound = true\n", 2, 1, "`bound` must be a whole number", "bound = 4"),
    ("[tool.golsc-rules]\ncorpus = [\"nowhere/\"]\n", 2, 11,
     "`corpus`: no such file or folder: nowhere/", "paths are read against the folder of"),
    ("[tool.golsc-rules]\nselect = [\"V2\", \"ZZ9\"]\n", 2, 17,
     "unknown lint code or prefix: ZZ9", "`golsc-rules rules` lists the codes"),
    ("[tool.golsc-rules]\n\n[tool.golsc-rules.per-file-ignores]\n\"a/*\" = \"V201\"\n", 3, 1,
     "`per-file-ignores` must map globs to lists of codes", "per-file-ignores = {"),
    ("[tool.golsc-rules]\nbound = = 3\n", 2, 9, "invalid TOML", "toml.io"),
])
def test_a_bad_setting_is_a_located_error_and_exit_2(tmp_path, monkeypatch, text, line, col,
                                                     message, help_):
    (tmp_path / "pyproject.toml").write_text(text, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(GolscError) as info:
        load_config(tmp_path / "pyproject.toml")
    [d] = info.value.diagnostics
    assert (d.code, d.span.line, d.span.col) == ("E160", line, col), d
    r = cli("list")
    assert r.code == 2, r.output
    assert f"pyproject.toml:{line}:{col}: E160 error: {message}" in r.stderr
    assert "  help: " in r.stderr and help_ in r.stderr
    assert "Traceback" not in r.output


def test_a_golsc_rules_toml_takes_its_keys_at_the_top(tmp_path, monkeypatch):
    (tmp_path / "golsc-rules.toml").write_text("[tool.golsc-rules]\nbound = 3\n",
                                               encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    r = cli("list")
    assert r.code == 2
    assert "golsc-rules.toml:1:1: E160 error: unknown setting `tool`" in r.stderr
    assert "at its top level" in r.stderr


# ---- which corpus, and the command line over the config ---------------------------------------
@pytest.fixture
def project(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A project folder whose golsc-rules.toml names a small corpus of its own (4 rules)."""
    write_corpus(tmp_path / "corpus")
    (tmp_path / "golsc-rules.toml").write_text(
        'corpus = ["corpus/rules"]\nvocabulary = ["corpus/vocab"]\nbound = 2\n',
        encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_commands_read_the_configured_corpus_and_say_so(project):
    r = cli("--verbose", "list")
    assert r.code == 0, r.output
    assert r.stdout.splitlines()[-1] == "4 rules"
    assert "TS-001" in r.stdout
    [line] = [x for x in r.stderr.splitlines() if x.startswith("corpus: ")]
    assert line.startswith("corpus: 4 rules (")
    assert "rules: corpus/rules; vocabulary: corpus/vocab; config: golsc-rules.toml" in line
    assert "corpus: " not in cli("list").stderr  # only under --verbose
    assert choose_corpus(Config()).origin == ("rules: the bundled corpus; vocabulary: with "
                                              "the rules; config: no config file")


def test_the_command_line_overrides_the_config(project):
    other = write_corpus(project / "other", {"one.rules": block("OT-001", "forall x. "
                                                                "Stopped(x) -> may Proceed(x)")})
    r = cli("list", "--rules", other / "rules", "--vocab", other / "vocab")
    assert r.code == 0, r.output
    assert r.stdout.splitlines() == [r.stdout.splitlines()[0], "1 rule"]
    assert r.stdout.startswith("OT-001")
    by_config = cli("prove", "--check", "conflicts")
    assert "ground over 2 entities" in by_config.stdout, by_config.output
    by_option = cli("prove", "--check", "conflicts", "--bound", "3")
    assert "ground over 3 entities" in by_option.stdout, by_option.output


def test_select_and_per_file_ignores_of_the_config_apply_to_lint(project):
    (project / "corpus" / "rules" / "typo.rules").write_text(
        block("TS-950", "forall x, y. Vehicle(x) & InPathOff(y, x) -> must Yield(x, y)"),
        encoding="utf-8")
    assert "V201" in cli("lint").stdout
    config = project / "golsc-rules.toml"
    config.write_text(config.read_text(encoding="utf-8")
                      + 'per-file-ignores = { "corpus/rules/typo.rules" = ["V2"] }\n',
                      encoding="utf-8")
    r = cli("lint")
    assert "V201" not in r.output and r.code == 0, r.output
    assert "V201" in cli("--isolated", "lint", "corpus/rules", "--vocab", "corpus/vocab").stdout
    config.write_text('corpus = ["corpus/rules"]\nvocabulary = ["corpus/vocab"]\n'
                      'ignore = ["V201"]\n', encoding="utf-8")
    assert cli("lint").code == 0
    assert "V201" in cli("lint", "--ignore", "R4").stdout  # the option replaces the key


def test_extend_rules_adds_to_the_configured_corpus_and_finds_the_conflict(project):
    new = project / "new.rules"
    new.write_text(GO, encoding="utf-8")
    r = cli("prove", "--extend-rules", new, "--check", "conflicts")
    assert r.code == 1, r.output
    assert "Z502 error: rules TS-002 and TS-900 conflict" in r.stdout, r.output
    assert r.stdout.splitlines()[-1] == "5 rules: failed"
    # --rules alone checks the new rule on its own: a pass that means nothing, and a warning
    alone = cli("prove", "--rules", new, "--vocab", "corpus/vocab", "--check", "conflicts")
    assert alone.code == 0, alone.output
    assert alone.stdout.splitlines()[-1] == "1 rules: passed up to 2 entities", alone.output
    assert "warning: checking 1 rule on its own, not against the bundled corpus" in alone.stderr
    assert "--extend-rules FILE" in alone.stderr


def test_extend_rules_adds_to_the_bundled_corpus(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    new = tmp_path / "new.rules"
    new.write_text(PEDESTRIAN_YIELDS, encoding="utf-8")
    r = cli("list", "--extend-rules", new)
    assert r.code == 0, r.output
    *rows, total = r.stdout.splitlines()
    assert total == f"{len(rows)} rules" and len(rows) > 150
    assert "EX-902" in r.stdout and "RB-002" in r.stdout
    choice = choose_corpus(Config(), extend_rules=[new])
    assert choice.bundled and choice.rules == (corpus_dir(), new)
    # the witness of the conflict: the new rule and a corpus rule conclude exclusive duties
    scene = tmp_path / "scene.json"
    scene.write_text('{"entities": {"p1": "pedestrian", "v1": "vehicle"}, "facts": '
                     '["Hazard(v1, p1)", "MakesEyeContact(p1, v1)", "WaitingAtCurb(p1)", '
                     '"~InCrosswalk(p1)"]}', encoding="utf-8")
    closure = cli("closure", "--extend-rules", new, "--facts", scene)
    assert "MustYield(p1, v1)\n  by EX-902" in closure.stdout, closure.output
    assert "MustYield(v1, p1)\n  by PD-008" in closure.stdout, closure.output


def test_extend_vocab_adds_to_the_bundled_vocabulary(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "extra.vocab").write_text(
        'observable Dazzled(road_user)\n  reads "{1} is dazzled"\n'
        '  means "blinded by a low sun or headlights"\n', encoding="utf-8")
    (tmp_path / "sun.rules").write_text(
        'rule EX-904 "Slow down when dazzled"\n  handbook "Pedestrians and crosswalks > Crosswalks"'
        '\n  fol forall x. Vehicle(x) & Dazzled(x) & Stopped(x) -> must Stop(x)\n',
        encoding="utf-8")
    replaced = cli("list", "--rules", "sun.rules", "--vocab", "extra.vocab")
    assert replaced.code == 2  # the vocabulary given replaces the bundled one: no Vehicle
    extended = cli("list", "--rules", "sun.rules", "--extend-vocab", "extra.vocab")
    assert extended.code == 0, extended.output
    assert extended.stdout.splitlines()[-1] == "1 rule"


def test_a_missing_extension_is_bad_input(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = cli("list", "--extend-rules", "nope.rules")
    assert r.code == 2
    assert "E110 error: no such file or folder: nope.rules" in r.stderr


# ---- the corpus cache -------------------------------------------------------------------------
def test_a_cache_hit_gives_the_same_diagnostics(tmp_path, monkeypatch, own_cache):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "typo.rules").write_text(TYPO, encoding="utf-8")
    first = cli("--verbose", "lint", "typo.rules")
    assert "parsed, now cached" in first.stderr, first.stderr
    second = cli("--verbose", "lint", "typo.rules")
    assert "from the cache" in second.stderr, second.stderr
    assert cache.last_outcome() == "hit"
    corpus, diags = load_corpus([Path("typo.rules")])  # the same paths: the same entry
    assert cache.last_outcome() == "hit"
    assert corpus.english is not None  # rebuilt from the vocabulary, not pickled
    off = cli("--no-cache", "lint", "typo.rules")
    assert cache.last_outcome() == "off"
    assert first.code == second.code == off.code == 1
    assert "typo.rules:3:49: V201 error: unknown predicate 'InPathOff'" in first.stdout
    assert first.stdout == second.stdout == off.stdout


def test_no_cache_by_environment(tmp_path, monkeypatch, own_cache):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a.rules").write_text(TYPO, encoding="utf-8")
    monkeypatch.setenv(cache.ENV_DISABLE, "1")
    load_corpus([tmp_path / "a.rules"])
    assert cache.last_outcome() == "off"


def _entry(paths: list[Path]) -> Path:
    key = cache.corpus_key(paths, None)
    assert key is not None
    return cache.cache_dir() / f"corpus-{key[:40]}.pickle"


@pytest.mark.parametrize("damage", ["garbage", "truncated", "other-key", "not-a-corpus"])
def test_a_corrupt_cache_entry_is_ignored_and_rewritten(tmp_path, monkeypatch, damage):
    import pickle

    monkeypatch.chdir(tmp_path)
    root = write_corpus(tmp_path / damage, {"t.rules": block(
        "TS-960", "forall x, y. Vehicle(x) & InPathOff(y, x) -> must Yield(x, y)")})
    fresh = load_corpus([root])
    assert [d.code for d in fresh[1]] == ["V201"]
    entry = _entry([root])
    good = entry.read_bytes()
    head = good[:good.index(b"\n", len(b"golsc-rules corpus cache 1\n")) + 1]
    entry.write_bytes({"garbage": b"\x00\xffnot a pickle",
                       "truncated": good[:len(good) // 2],
                       "other-key": good.replace(head[-41:-1], b"0" * 40),
                       "not-a-corpus": head + pickle.dumps(("a", True, []))}[damage])
    again = load_corpus([root])
    assert cache.last_outcome() == "miss"
    assert again[1] == fresh[1] and again[0].rules == fresh[0].rules
    assert entry.read_bytes() == good  # rewritten
    load_corpus([root])
    assert cache.last_outcome() == "hit"


def test_the_key_changes_with_the_rules_and_the_result_is_never_stale(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    root = write_corpus(tmp_path / "c")
    before = cache.corpus_key([root], None)
    assert cache.corpus_key([root], None) == before
    assert len(load_corpus([root])[0].rules) == 4
    rules = root / "rules" / "clean.rules"
    rules.write_text(rules.read_text(encoding="utf-8") + "\n" + GO, encoding="utf-8")
    assert cache.corpus_key([root], None) not in (before, None)
    assert len(load_corpus([root])[0].rules) == 5
    assert cache.last_outcome() == "miss"
    (root / "vocab" / "test.vocab").write_text(
        (root / "vocab" / "test.vocab").read_text(encoding="utf-8") + "\n", encoding="utf-8")
    assert cache.corpus_key([root], None) != before
    assert cache.corpus_key([tmp_path / "missing"], None) is None


def test_the_key_changes_with_the_working_folder(tmp_path, monkeypatch):
    root = write_corpus(tmp_path / "c")
    monkeypatch.chdir(tmp_path)
    here = cache.corpus_key([root], None)
    monkeypatch.chdir(root)
    assert cache.corpus_key([root], None) != here


def test_an_unwritable_cache_is_only_slower(tmp_path, monkeypatch):
    blocker = tmp_path / "a-file"
    blocker.write_text("", encoding="utf-8")
    monkeypatch.setenv(cache.ENV_DIR, str(blocker / "cache"))
    (tmp_path / "a.rules").write_text(TYPO, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    corpus, diags = load_corpus([tmp_path / "a.rules"])
    assert cache.last_outcome() == "miss"
    assert [d.code for d in diags] == ["V201"]


def test_the_cache_folder_follows_the_platform_convention(monkeypatch, tmp_path):
    monkeypatch.delenv(cache.ENV_DIR)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    if sys.platform.startswith("linux"):
        assert cache.cache_dir() == tmp_path / "golsc-rules"
    monkeypatch.setenv(cache.ENV_DIR, str(tmp_path / "own"))
    assert cache.cache_dir() == tmp_path / "own"


def test_a_fresh_process_reads_the_corpus_from_the_cache(tmp_path, own_cache):
    """The one subprocess: a second command in a new process does not parse the rules."""
    root = write_corpus(tmp_path / "c")
    env = dict(os.environ, **{cache.ENV_DIR: str(own_cache)})
    env.pop(cache.ENV_DISABLE, None)

    def run() -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "golsc_rules", "--verbose", "list",
                               "--rules", str(root)], cwd=tmp_path, env=env,
                              capture_output=True, text=True, timeout=120)

    first, second = run(), run()
    assert first.returncode == second.returncode == 0, first.stderr
    assert first.stdout == second.stdout
    assert "(parsed, now cached)" in first.stderr, first.stderr
    assert "(from the cache)" in second.stderr, second.stderr


@pytest.mark.slow
def test_extend_rules_finds_the_conflict_with_the_bundled_corpus(tmp_path, monkeypatch):
    """The issue's false pass: `prove --rules new.rules --check conflicts` passes on the new
    rule alone; with --extend-rules it is checked against the bundled rules."""
    monkeypatch.chdir(tmp_path)
    new = tmp_path / "new.rules"
    new.write_text(PEDESTRIAN_YIELDS, encoding="utf-8")
    r = cli("prove", "--extend-rules", new, "--check", "conflicts", "--timeout", "30")
    assert r.code == 1, r.output
    assert "Z502" in r.stdout and "EX-902" in r.stdout


@pytest.mark.slow
def test_the_load_bench_runs_and_agrees_with_clingo():
    pytest.importorskip("clingo")
    out = subprocess.run([sys.executable, str(REPO / "bench" / "bench_load.py"), "--quick"],
                         capture_output=True, text=True, timeout=600, check=False)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "same derived atoms as clingo: yes" in out.stdout
    assert "| ours, warm cache |" in out.stdout


def test_docs_describe_every_setting():
    from golsc_rules.config import _KEYS

    text = (REPO / "docs" / "cli.md").read_text(encoding="utf-8")
    missing = [k for k in _KEYS if f"`{k}`" not in text]
    assert not missing, missing
