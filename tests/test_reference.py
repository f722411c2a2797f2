"""The lint code registry, its reference pages and the vocabulary page (golsc_rules.reference)."""

from __future__ import annotations

import importlib
import pkgutil
import re
from pathlib import Path

import pytest

from golsc_rules import reference
from golsc_rules.config import load_config
from golsc_rules.errors import GolscError, Severity
from golsc_rules.ir.cases import load_cases
from golsc_rules.ir.corpus import Corpus, load_corpus
from golsc_rules.ir.facts import from_english, from_fol
from golsc_rules.ir.rounds import parse_round
from golsc_rules.ir.scene import parse_scene
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.lint import rules as rules_pkg
from golsc_rules.lint.base import LintRule
from golsc_rules.lint.registry import all_rules
from golsc_rules.lint.runner import lint
from golsc_rules.render.english import rule_sentence
from golsc_rules.resources import corpus_dir
from golsc_rules.syntax.english import parse_english_facts
from golsc_rules.syntax.fol import parse_literals
from golsc_rules.syntax.source import Source

REPO = Path(__file__).resolve().parent.parent
PACKAGE = REPO / "golsc_rules"
DOCS = REPO / "docs"
RULES = all_rules()
QUOTED_CODE = re.compile(r"""["']([A-Z][0-9]{3})["']""")
EMITTED = re.compile(r"""\b(error|warning)\(\s*["']([A-Z][0-9]{3})["']""")
REGENERATE = "stale docs: run `python -m golsc_rules.reference docs` and commit the result"


def _sources() -> dict[Path, str]:
    """Every module of golsc_rules except the lint rule modules (they define codes)."""
    return {p: p.read_text(encoding="utf-8") for p in sorted(PACKAGE.rglob("*.py"))
            if rules_pkg.__name__.replace(".", "/") not in p.as_posix()}


def _rule_classes() -> list[tuple[str, type[LintRule]]]:
    """(module name, class) for every lint rule class, duplicates included."""
    out = []
    for info in pkgutil.iter_modules(rules_pkg.__path__):
        module = importlib.import_module(f"{rules_pkg.__name__}.{info.name}")
        out.extend((info.name, v) for v in vars(module).values()
                   if isinstance(v, type) and issubclass(v, LintRule) and v is not LintRule
                   and v.__module__ == module.__name__)
    return out


# ---- the registry ---------------------------------------------------------------------------
def test_codes_are_unique_and_well_formed() -> None:
    classes = _rule_classes()
    codes = [cls.code for _, cls in classes]
    assert len(codes) == len(set(codes)), f"duplicate codes: {sorted(c for c in codes if codes.count(c) > 1)}"
    names = [cls.name for _, cls in classes]
    assert len(names) == len(set(names)), "two lint rules share a name"
    for module, cls in classes:
        assert re.fullmatch(r"[A-Z][0-9]{3}", cls.code), cls.code
        assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*", cls.name), (cls.code, cls.name)
        assert module.startswith(cls.code.lower() + "_"), (module, cls.code)
        assert isinstance(cls.severity, Severity)
    assert len([m for m, _ in classes]) == len({m for m, _ in classes})


def test_every_emitted_code_is_registered() -> None:
    found: dict[str, list[str]] = {}
    for path, text in _sources().items():
        for code in QUOTED_CODE.findall(text):
            found.setdefault(code, []).append(str(path.relative_to(REPO)))
    assert len(found) > 20, "the search for emitted codes found almost nothing: is the regex broken?"
    missing = {code: files for code, files in found.items() if code not in RULES}
    assert not missing, f"codes emitted but without a lint rule module: {missing}"


def test_emitted_severity_matches_the_registry() -> None:
    for path, text in _sources().items():
        for kind, code in EMITTED.findall(text):
            expected = Severity.WARNING if kind == "warning" else Severity.ERROR
            assert RULES[code].severity is expected, f"{code} is emitted as {kind} in {path.name}"


# ---- the lint pages -------------------------------------------------------------------------
@pytest.mark.parametrize("code", list(RULES))
def test_every_code_has_a_page_with_all_sections(code: str) -> None:
    rule = RULES[code]
    summary, _, sections = reference.rule_doc(rule)
    assert summary and summary.endswith("."), f"{code}: the docstring needs a one-line summary"
    for title in reference.SECTIONS:
        assert sections.get(title, "").strip(), f"{code}: section '## {title}' is missing or empty"
    page = reference.lint_pages()[f"{code}.md"]
    assert page.startswith(f"# {code} {rule.name}\n\n{summary}\n")
    assert f"Severity: {rule.severity.value}" in page
    for title in reference.SECTIONS:
        assert f"\n## {title}\n" in page


def test_index_links_every_page() -> None:
    pages = reference.lint_pages()
    assert set(pages) == {f"{c}.md" for c in RULES} | {"index.md"}
    index = pages["index.md"]
    for code, rule in RULES.items():
        assert f"| [{code}]({code}.md) | {rule.name} | {rule.severity.value} |" in index


def test_rule_doc_splits_sections() -> None:
    class Demo(LintRule):
        """One line.

        More words.

        ## What it catches
        A | B.

        ## Fix
        Do it.
        """

        code = "Z999"
        name = "demo"

    summary, intro, sections = reference.rule_doc(Demo)
    assert (summary, intro) == ("One line.", "More words.")
    assert sections == {"What it catches": "A | B.", "Fix": "Do it."}
    assert "| [Z999](Z999.md) | demo | error | One line. |" in reference.lint_index({"Z999": Demo})


# ---- the examples in the docstrings ----------------------------------------------------------
VOCAB_WORDS = ("sort ", "observable ", "action ", "disjoint ", "exclusive ", "never ",
               "constraint ")
HOST_RULE = '''rule TS-999 "Stop for a steady red light"
  handbook "Traffic signals > Solid red"
  fol forall x. FacesRed(x) -> must Stop(x)
'''


def _blocks(text: str) -> list[str]:
    return [b for b in re.findall(r"```\n(.*?)```", text, re.DOTALL) if "..." not in b]


@pytest.fixture(scope="module")
def bundled(tmp_path_factory: pytest.TempPathFactory) -> tuple[Corpus, set[str]]:
    """The bundled vocabulary (with its English grammar) and the bundled corpus's rule ids."""
    host = tmp_path_factory.mktemp("host") / "host.rules"
    host.write_text(HOST_RULE, encoding="utf-8")
    corpus, _ = load_corpus([host], [corpus_dir() / "vocab"])
    return corpus, {r.id for r in load_corpus(None, None)[0].rules}


def _fact_codes(text: str, corpus: Corpus) -> set[str]:
    """The codes of a facts file (FOL literals when it has parentheses, else English)."""
    src = Source.of("facts.txt", text)
    try:
        if "(" in text:
            _, diags = from_fol(parse_literals(src), corpus.vocabulary)
        else:
            assert corpus.english is not None
            facts = parse_english_facts(corpus.english, corpus.vocabulary, src)
            _, diags = from_english(facts, corpus.vocabulary)
    except GolscError as exc:
        diags = exc.diagnostics
    return {d.code for d in diags}


def _codes_of(block: str, code: str, folder: Path, bundled: tuple[Corpus, set[str]]
              ) -> set[str] | None:
    """The codes a docstring snippet produces, or None for a snippet that is not a whole file:
    a rule file (lint, then its rules rendered in English), a vocabulary file (added to the
    bundled one), a round or a scene (JSON), a test file, a pyproject.toml (E160), or a facts
    file (for E120)."""
    folder.mkdir(parents=True)
    corpus, rule_ids = bundled
    vocab = [corpus_dir() / "vocab"]
    if code == "E120":
        return _fact_codes(block, corpus)
    if block.startswith("{") and '"vehicles"' in block:  # a replay run record (E170)
        from golsc_rules.report import parse_record
        return {d.code for d in parse_record(Source.of("run.json", block), "run")[1]}
    if block.startswith("{") and '"views"' in block:
        _, diags = parse_round(Source.of("round.json", block), corpus.vocabulary)
        return {d.code for d in diags}
    if block.startswith("{"):
        _, diags = parse_scene(Source.of("scene.json", block), corpus.vocabulary)
        return {d.code for d in diags}
    if block.startswith("[tool.golsc-rules]"):
        (folder / "pyproject.toml").write_text(block, encoding="utf-8")
        try:
            load_config(folder / "pyproject.toml")
        except GolscError as exc:
            return {d.code for d in exc.diagnostics}
        return set()
    if block.startswith("test "):
        (folder / "x.tests").write_text(block, encoding="utf-8")
        _, diags = load_cases([folder], corpus.vocabulary, corpus.english, rule_ids)
        return {d.code for d in diags}
    if block.startswith("rule "):
        (folder / "x.rules").write_text(block, encoding="utf-8")
    elif block.startswith(VOCAB_WORDS):
        (folder / "x.rules").write_text(HOST_RULE, encoding="utf-8")
        (folder / "x.vocab").write_text(block, encoding="utf-8")
        vocab.append(folder / "x.vocab")
    else:
        return None
    result = lint([folder / "x.rules"], vocab, deep=RULES[code].deep)
    codes = {d.code for d in result.diagnostics}
    for rule in result.corpus.rules:
        try:
            rule_sentence(result.corpus.vocabulary, rule.logic)
        except GolscError as exc:
            codes.update(d.code for d in exc.diagnostics)
    return codes


# Codes whose example is described in words: bad bytes, sizes, paths, formatter bugs.
WORDS_ONLY = {"E101", "E102", "E103", "E104", "E105", "E110", "F001"}


@pytest.mark.parametrize("code", [c for c, r in RULES.items() if r.check is LintRule.check])
def test_front_end_examples_produce_their_code(code: str, tmp_path: Path,
                                               bundled: tuple[Corpus, set[str]]) -> None:
    """Each complete snippet under "Example" produces the code; each under "Fix" does not."""
    _, _, sections = reference.rule_doc(RULES[code])
    checked = 0
    for i, block in enumerate(_blocks(sections["Example"])):
        codes = _codes_of(block, code, tmp_path / f"example{i}", bundled)
        assert codes is None or code in codes, f"{code} example {i} gives {sorted(codes)}"
        checked += codes is not None
    assert checked or code in WORDS_ONLY, f"{code}: no example snippet could be checked"
    for i, block in enumerate(_blocks(sections["Fix"])):
        codes = _codes_of(block, code, tmp_path / f"fix{i}", bundled)
        assert codes is None or code not in codes, f"{code} fix {i} still gives {code}"


# ---- the vocabulary page --------------------------------------------------------------------
def test_vocabulary_page(vocab: Vocabulary) -> None:
    page = reference.vocabulary_page(vocab)
    assert page.startswith("# Vocabulary reference\n")
    sections = re.findall(r"^## (.+)$", page, re.MULTILINE)
    assert sections == ["Sorts", "Disjoint sorts", "Observable predicates", "Actions",
                        "Integrity constraints"]
    assert "- `road_user`: road user (`RoadUser`)\n  - `vehicle`: vehicle (`Vehicle`)\n" \
           "    - `emergency_vehicle`: emergency vehicle (`EmergencyVehicle`)\n" in page
    assert "- `vehicle`, `pedestrian`\n" in page
    assert "| `InPathOf` | `road_user`, `road_user` | x is in the path of y |" in page
    assert "| `Stopped` | `road_user` | x is stopped | the road user is at a complete stop " \
           "| `speed < 0.1 m/s` |" in page
    assert "| `Yield` | `road_user`, `road_user` | x must yield to y |" in page
    assert "| `exclusive must Yield(x, y), must Yield(y, x)` | not both *x must yield to y* " \
           "and *y must yield to x* |" in page
    assert "| `Vehicle` |" not in page  # sort predicates are listed with their sorts


def test_disjoint_groups_rebuild_declarations(vocab: Vocabulary) -> None:
    assert reference.disjoint_groups(vocab) == [["road_user", "place"], ["vehicle", "pedestrian"]]


def test_load_vocabulary_refuses_a_broken_one(tmp_path: Path) -> None:
    (tmp_path / "bad.vocab").write_text('sort a "a"\nsort a "again"\n', encoding="utf-8")
    with pytest.raises(GolscError):
        reference.load_vocabulary(tmp_path)


# ---- the committed docs ---------------------------------------------------------------------
def test_committed_docs_are_current() -> None:
    generated = reference.generated_docs()
    for rel, text in generated.items():
        path = DOCS / rel
        assert path.is_file(), f"{rel} is missing; {REGENERATE}"
        assert path.read_text(encoding="utf-8") == text, f"{rel} differs; {REGENERATE}"
    committed = {f"lint/{p.name}" for p in (DOCS / "lint").glob("*.md")}
    stale = committed - set(generated)
    assert not stale, f"pages of codes that no longer exist: {sorted(stale)}; {REGENERATE}"


def test_main_writes_the_docs_and_lists_them(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "lint").mkdir()
    (tmp_path / "lint" / "Z999.md").write_text("stale", encoding="utf-8")
    (tmp_path / "lint" / "notes.md").write_text("kept", encoding="utf-8")
    reference.main([str(tmp_path)])
    listed = capsys.readouterr().out.splitlines()
    expected = {tmp_path / rel for rel in reference.generated_docs()}
    assert {Path(line) for line in listed} == expected
    assert all(p.is_file() for p in expected)
    assert not (tmp_path / "lint" / "Z999.md").exists()
    assert (tmp_path / "lint" / "notes.md").read_text(encoding="utf-8") == "kept"
