"""Shared fixtures: a small self-contained corpus written to tmp_path, and the CLI as a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

from golsc_rules.errors import Severity
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.vocabulary import Vocabulary, build_vocabulary
from golsc_rules.syntax.english import EnglishGrammar, build_english

settings.register_profile("default", max_examples=150, deadline=None,
                          suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                 HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))



def pytest_configure(config: pytest.Config) -> None:
    """The corpus load cache (golsc_rules/ir/cache.py) in a folder of this run, never the
    user's: hermetic, and warm for every command the suite starts after the first."""
    if "GOLSC_RULES_CACHE_DIR" not in os.environ:
        import tempfile

        _OWN_CACHE.append(tempfile.mkdtemp(prefix="golsc-rules-cache-"))
        os.environ["GOLSC_RULES_CACHE_DIR"] = _OWN_CACHE[0]


def pytest_unconfigure(config: pytest.Config) -> None:
    import shutil

    for folder in _OWN_CACHE:
        shutil.rmtree(folder, ignore_errors=True)


_OWN_CACHE: list[str] = []


TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
GOLDEN = TESTS / "golden"

VOCAB_TEXT = '''\
# A small test vocabulary.
sort road_user "road user"
sort vehicle < road_user "vehicle"
sort emergency_vehicle < vehicle "emergency vehicle"
sort pedestrian < road_user "pedestrian"
sort place "place"
sort intersection < place "intersection"

disjoint vehicle, pedestrian
disjoint road_user, place

observable InPathOf(road_user, road_user)
  reads "{1} is in the path of {2}"
  means "the first is on the path the second would sweep"

observable CanSee(road_user, road_user)
  reads "{1} can see {2}"
  means "the first has a clear line of sight to the second"

observable PathsCross(road_user, road_user)
  reads "the paths of {1} and {2} cross"
  means "the intended paths conflict"

observable Stopped(road_user)
  reads "{1} is stopped"
  means "the road user is at a complete stop"
  threshold "speed < 0.1 m/s"

observable TurningLeft(road_user)
  reads "{1} is turning left"
  means "the road user is turning left"

observable EmergencyMode(vehicle)
  reads "{1} is using its siren"
  means "siren and red lights on"

observable At(road_user, place)
  reads "{1} is at {2}"
  means "the road user is at the place"

action Yield(road_user, road_user)
  reads "{1} yield to {2}"
  means "the first lets the second go first"

action Stop(road_user)
  reads "{1} stop"
  means "come to a complete stop"

action Proceed(road_user)
  reads "{1} proceed"
  means "go on"

action Overtake(road_user, road_user)
  reads "{1} overtake {2}"
  means "pass the other going the same way"

exclusive must Stop(x), must Proceed(x)
exclusive must Yield(x, y), must Yield(y, x)
'''

CHAPTERS_TEXT = '''\
# test chapters
Right-of-way and intersections
Pedestrians and crosswalks
'''

def _clean_rules() -> str:
    return '''\
# A clean rule file: every predicate used, every action concluded.
rule TS-001 "Yield to a pedestrian in your path"
  handbook "Pedestrians and crosswalks > Crosswalks"
  statute "CVC 21950(a)"
  source "H24"
  fol forall x, y. Vehicle(x) & Pedestrian(y) & InPathOf(y, x) -> must Yield(x, y)
  english "If x is a vehicle and a pedestrian y is in the path of x, then x must yield to y."

rule TS-002 "Stop when you cannot see a road user whose path crosses yours"
  handbook "Right-of-way and intersections > Visibility"
  # a comment inside a rule
  fol forall x, y. PathsCross(x, y) & ~CanSee(x, y) -> must Stop(x)
        unless EmergencyVehicle(x) & EmergencyMode(x)

rule TS-003 "Proceed or overtake"
  handbook "Right-of-way and intersections > Turning"
  fol forall x, y. Stopped(x) & (TurningLeft(x) | At(x, y)) & Intersection(y) -> may Proceed(x)

rule TS-004 "Overtake"
  handbook "Right-of-way and intersections > Passing"
  english "If a vehicle x is in the path of y, then y should overtake x."
'''


CLEAN_RULES = _clean_rules()


@dataclass
class CliResult:
    code: int
    stdout: str
    stderr: str

    @property
    def output(self) -> str:
        return self.stdout + self.stderr


def invoke(*args: object) -> CliResult:
    """The command in this process (typer's runner: a process start costs about a second). Bad
    input must be an exit with a message, never an exception escaping the command."""
    from typer.testing import CliRunner

    from golsc_rules.cli.main import app

    result = CliRunner().invoke(app, [str(a) for a in args])
    assert result.exception is None or isinstance(result.exception, SystemExit), \
        repr(result.exception)
    return CliResult(result.exit_code, result.stdout, result.stderr)


def _cli_command() -> list[str]:
    script = Path(sys.executable).with_name("golsc-rules")
    if script.is_file() and os.access(script, os.X_OK):
        return [str(script)]
    return [sys.executable, "-m", "golsc_rules"]


def run_cli(*args: str | os.PathLike[str], cwd: Path | None = None, timeout: float = 60,
            input: bytes | None = None) -> CliResult:
    """Run the installed `golsc-rules` command; never raises for a non-zero exit."""
    env = dict(os.environ, COLUMNS="200", NO_COLOR="1", PYTHONIOENCODING="utf-8")
    proc = subprocess.run([*_cli_command(), *map(str, args)], cwd=cwd, capture_output=True,
                          timeout=timeout, env=env, input=input)
    return CliResult(proc.returncode, proc.stdout.decode("utf-8", "replace"),
                     proc.stderr.decode("utf-8", "replace"))


@pytest.fixture
def cli():
    return run_cli


def write_corpus(root: Path, rules: dict[str, str] | None = None, vocab: str = VOCAB_TEXT,
                 chapters: str = CHAPTERS_TEXT) -> Path:
    """A corpus folder: vocab/test.vocab, rules/*.rules, handbook-chapters.txt."""
    (root / "vocab").mkdir(parents=True, exist_ok=True)
    (root / "rules").mkdir(parents=True, exist_ok=True)
    (root / "vocab" / "test.vocab").write_text(vocab, encoding="utf-8")
    (root / "handbook-chapters.txt").write_text(chapters, encoding="utf-8")
    for name, text in (rules if rules is not None else {"clean.rules": CLEAN_RULES}).items():
        (root / "rules" / name).write_text(text, encoding="utf-8")
    return root


@pytest.fixture
def corpus_dir(tmp_path: Path) -> Path:
    """A clean, self-contained corpus folder."""
    return write_corpus(tmp_path / "corpus")


@pytest.fixture
def make_corpus(tmp_path: Path):
    """Write a corpus with the given rule files; returns its folder."""
    counter = [0]

    def make(rules: dict[str, str] | str, vocab: str = VOCAB_TEXT,
             chapters: str = CHAPTERS_TEXT) -> Path:
        counter[0] += 1
        files = {"test.rules": rules} if isinstance(rules, str) else rules
        return write_corpus(tmp_path / f"corpus{counter[0]}", files, vocab, chapters)

    return make


def block(rule_id: str, fol: str) -> str:
    """One rule of the test vocabulary, with a valid citation."""
    return (f'rule {rule_id} "test rule"\n  handbook "Right-of-way and intersections > test"\n'
            f"  fol {fol}\n")


@pytest.fixture
def corpus_of(tmp_path: Path):
    """A loaded corpus of (id, FOL) rules over the test vocabulary (or another), error-free."""
    counter = [0]

    def make(*rules: tuple[str, str], vocab: str = VOCAB_TEXT) -> Corpus:
        counter[0] += 1
        text = "\n".join(block(i, f) for i, f in rules)
        root = write_corpus(tmp_path / f"c{counter[0]}", {"t.rules": text}, vocab)
        corpus, diags = load_corpus([root])
        assert [d for d in diags if d.severity == Severity.ERROR] == []
        return corpus

    return make


@pytest.fixture(scope="session")
def vocab_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("vocab") / "test.vocab"
    path.write_text(VOCAB_TEXT, encoding="utf-8")
    return path


@pytest.fixture(scope="session")
def vocab(vocab_file: Path) -> Vocabulary:
    v, diags = build_vocabulary([vocab_file])
    assert diags == []
    return v


@pytest.fixture(scope="session")
def english(vocab: Vocabulary) -> EnglishGrammar:
    return build_english(vocab)


@pytest.fixture
def load(tmp_path: Path):
    """Load a corpus folder written from rule text; returns (corpus, diagnostics)."""

    def do(rules: str, vocab: str = VOCAB_TEXT) -> tuple[Corpus, list]:
        root = write_corpus(tmp_path / "load", {"test.rules": rules}, vocab)
        return load_corpus([root])

    return do


# ---- helpers: one formula through a front end and the IR builder --------------------------------
def fol_logic(text: str, vocab: Vocabulary, path: str = "t.rules"):
    """FOL rule formula text -> (RuleLogic | None, sorts, diagnostics)."""
    from golsc_rules.ir.build import build_rule_logic
    from golsc_rules.syntax.fol import parse_rule_formula
    from golsc_rules.syntax.source import Source

    return build_rule_logic(parse_rule_formula(Source.of(path, text)), vocab)


def english_logic(text: str, vocab: Vocabulary, grammar: EnglishGrammar, path: str = "t.rules"):
    """An English rule sentence -> (RuleLogic | None, sorts, diagnostics)."""
    from golsc_rules.ir.build import build_rule_logic
    from golsc_rules.syntax.english import parse_english_rule
    from golsc_rules.syntax.source import Source

    src = Source.of(path, text)
    return build_rule_logic(parse_english_rule(grammar, vocab, src, 0, len(text)), vocab)


def codes_at(diags) -> set[tuple[str, int, int]]:
    """The (code, line, col) of each diagnostic."""
    return {(d.code, d.span.line if d.span else 0, d.span.col if d.span else 0) for d in diags}


def raised(fn, *args, **kwargs):
    """The diagnostics of the GolscError that fn raises (fails if it raises none)."""
    from golsc_rules.errors import GolscError

    with pytest.raises(GolscError) as info:
        fn(*args, **kwargs)
    return info.value.diagnostics


@pytest.fixture
def clean(tmp_path: Path) -> Path:
    """A small clean corpus (vocabulary and one rule file) in a temporary folder."""
    return write_corpus(tmp_path / "clean")
