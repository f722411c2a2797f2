"""The editor server over a real stdio session: pygls' language client starts
`python -m golsc_rules lsp` once for the module and sends the requests an editor sends."""

from __future__ import annotations

import asyncio
import shlex
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest
import yaml
from lsprotocol import types as T
from pygls.lsp.client import LanguageClient
from pygls.uris import from_fs_path

from conftest import REPO
from golsc_rules.fmt import format_source
from golsc_rules.lint.runner import lint
from golsc_rules.syntax.source import Source

VOCAB = """\
sort road_user "road user"
sort vehicle < road_user "vehicle"
sort pedestrian < road_user "pedestrian"
disjoint vehicle, pedestrian

observable InCrosswalk(pedestrian)
  reads "{1} is in a crosswalk"
  means "the pedestrian is on a marked or unmarked crosswalk"

action Yield(road_user, road_user)
  reads "{1} yield to {2}"
  means "the first lets the second go first"
"""

RULES = """\
rule PD-001 "Yield to pedestrians in a crosswalk"
  handbook "Pedestrians and crosswalks > Crosswalks"
  fol forall x, y. Vehicle(x) & Pedestrian(y) & InCrosswalk(y) -> must Yield(x, y)

rule PD-002 "Vehicles have the right-of-way outside crosswalks"
  handbook "Pedestrians and crosswalks > Crossing"
  fol forall x, y.   Vehicle(x) & Pedestrian(y) -> must not Yield(x, y)

priority PD-001 > PD-002
"""

TESTS = """\
test PD-001-pos "v1 must yield to p1"
  entities v1: vehicle, p1: pedestrian
  facts InCrosswalk(p1)
  expect MustYield(v1, p1) by PD-001
"""

TIMEOUT = 20.0  # [s] for one answer of the server (it answers in milliseconds)


@dataclass
class Session:
    client: LanguageClient
    loop: asyncio.AbstractEventLoop
    root: Path
    published: dict[str, list[T.PublishDiagnosticsParams]] = field(default_factory=dict)
    versions: dict[str, int] = field(default_factory=dict)

    def run(self, coro: Any) -> Any:
        return self.loop.run_until_complete(asyncio.wait_for(coro, TIMEOUT))

    def uri(self, name: str) -> str:
        return from_fs_path(str(self.root / name)) or ""

    def open(self, name: str, text: str) -> str:
        uri = self.uri(name)
        self.versions[uri] = 1
        self.published.pop(uri, None)
        language = Path(name).suffix.lstrip(".")
        self.client.text_document_did_open(T.DidOpenTextDocumentParams(
            T.TextDocumentItem(uri, language, 1, text)))
        return uri

    def change(self, uri: str, text: str) -> None:
        self.versions[uri] += 1
        self.client.text_document_did_change(T.DidChangeTextDocumentParams(
            T.VersionedTextDocumentIdentifier(self.versions[uri], uri),
            [T.TextDocumentContentChangeWholeDocument(text)]))

    def diagnostics(self, uri: str) -> list[T.Diagnostic]:
        """The diagnostics published for the document's current version."""
        async def wait() -> list[T.Diagnostic]:
            while True:
                for p in self.published.get(uri, []):
                    if p.version == self.versions[uri]:
                        return list(p.diagnostics)
                await asyncio.sleep(0.01)
        return self.run(wait())

    def at(self, uri: str, line: int, character: int) -> dict[str, Any]:
        return {"text_document": T.TextDocumentIdentifier(uri),
                "position": T.Position(line, character)}


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Session]:
    root = tmp_path_factory.mktemp("lsp") / "corpus"
    for name, text in (("vocab/core.vocab", VOCAB), ("rules/main.rules", RULES),
                       ("tests/main.tests", TESTS)):
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text, encoding="utf-8")
    loop = asyncio.new_event_loop()
    client = LanguageClient("golsc-rules-tests", "1")
    s = Session(client, loop, root)

    @client.feature(T.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    def published(params: T.PublishDiagnosticsParams) -> None:
        s.published.setdefault(params.uri, []).append(params)

    s.run(client.start_io(sys.executable, "-m", "golsc_rules", "lsp", cwd=str(root)))
    result = s.run(client.initialize_async(T.InitializeParams(
        capabilities=T.ClientCapabilities(), root_uri=from_fs_path(str(root)),
        initialization_options={"debounce": 0.01})))
    assert result.server_info is not None and result.server_info.name == "golsc-rules"
    client.initialized(T.InitializedParams())
    yield s
    s.run(client.shutdown_async(None))
    client.exit(None)
    s.run(client.stop())
    loop.close()


def _line_of(text: str, needle: str) -> tuple[int, int]:
    for number, line in enumerate(text.split("\n")):
        if needle in line:
            return number, line.index(needle)
    raise AssertionError(needle)


def test_a_typo_gets_the_lint_code_and_span_and_the_fix_clears_it(session: Session,
                                                                   tmp_path: Path) -> None:
    typo = RULES.replace("& InCrosswalk(y)", "& InCroswalk(y)")
    uri = session.open("rules/main.rules", typo)
    diags = session.diagnostics(uri)
    line, col = _line_of(typo, "InCroswalk")
    assert [(d.code, d.severity) for d in diags] == [("V201", T.DiagnosticSeverity.Error)]
    assert diags[0].range.start == T.Position(line, col)
    assert "did you mean 'InCrosswalk'?" in diags[0].message
    # the same span as `golsc-rules lint` gives for that text saved to a file
    (tmp_path / "main.rules").write_text(typo, encoding="utf-8")
    (found,) = [d for d in lint([tmp_path], [session.root / "vocab"]).diagnostics
                if d.span is not None and d.span.path.endswith("main.rules")]
    assert found.code == "V201"
    assert diags[0].range == T.Range(T.Position(found.span.line - 1, found.span.col - 1),
                                     T.Position(found.span.end_line - 1, found.span.end_col - 1))
    session.change(uri, RULES)
    assert session.diagnostics(uri) == []


def test_hover_shows_a_predicates_sorts_template_and_meaning(session: Session) -> None:
    uri = session.open("rules/main.rules", RULES)
    line, col = _line_of(RULES, "Yield(x, y)")
    hover = session.run(session.client.text_document_hover_async(
        T.HoverParams(**session.at(uri, line, col + 2))))
    text = hover.contents.value
    assert "**Yield**`(road_user, road_user)` · action" in text
    assert 'reads: "{1} yield to {2}"' in text
    assert "means: the first lets the second go first" in text
    assert "core.vocab:10:1" in text
    assert hover.range == T.Range(T.Position(line, col), T.Position(line, col + len("Yield")))


def test_definition_of_a_predicate_is_its_declaration(session: Session) -> None:
    uri = session.open("rules/main.rules", RULES)
    line, col = _line_of(RULES, "InCrosswalk")
    loc = session.run(session.client.text_document_definition_async(
        T.DefinitionParams(**session.at(uri, line, col))))
    assert loc.uri == session.uri("vocab/core.vocab")
    assert loc.range.start == T.Position(5, 0)


def test_a_rule_id_in_a_priority_and_in_a_test_jumps_to_the_rule(session: Session) -> None:
    rules = session.open("rules/main.rules", RULES)
    line, col = _line_of(RULES, "priority PD-001")
    loc = session.run(session.client.text_document_definition_async(
        T.DefinitionParams(**session.at(rules, line, col + len("priority PD-0")))))
    assert (loc.uri, loc.range.start) == (rules, T.Position(0, len("rule ")))
    tests = session.open("tests/main.tests", TESTS)
    assert session.diagnostics(tests) == []
    line, col = _line_of(TESTS, "by PD-001")
    loc = session.run(session.client.text_document_definition_async(
        T.DefinitionParams(**session.at(tests, line, col + len("by ")))))
    assert (loc.uri, loc.range.start) == (rules, T.Position(0, len("rule ")))


def test_a_test_file_naming_an_unknown_rule_gets_e141(session: Session) -> None:
    text = TESTS.replace("by PD-001", "by PD-009")
    uri = session.open("tests/other.tests", text)
    diags = session.diagnostics(uri)
    assert [d.code for d in diags] == ["E141"]
    line, col = _line_of(text, "PD-009")
    assert diags[0].range.start == T.Position(line, col)


def test_a_vocabulary_typo_is_reported_in_the_vocab_file(session: Session) -> None:
    text = VOCAB.replace("InCrosswalk(pedestrian)", "InCrosswalk(pedestrain)")
    uri = session.open("vocab/core.vocab", text)
    diags = session.diagnostics(uri)
    assert "V211" in [d.code for d in diags]
    line, col = _line_of(text, "pedestrain")
    assert next(d for d in diags if d.code == "V211").range.start == T.Position(line, col)
    twice = VOCAB + "\naction Yield(road_user, road_user)\n  reads \"{1} yield to {2}\"\n" \
        "  means \"the same again\"\n"
    session.change(uri, twice)
    (d,) = session.diagnostics(uri)
    # a location inside a message names the real file, not the server's private copy
    assert d.code == "V210" and "first declared at" in d.message
    assert "first declared at vocab/core.vocab:10:1" in d.message
    assert "golsc-rules-lsp" not in d.message
    session.change(uri, VOCAB)
    assert session.diagnostics(uri) == []


def test_completion_offers_predicates_and_sorts(session: Session) -> None:
    uri = session.open("rules/main.rules", RULES)
    result = session.run(session.client.text_document_completion_async(
        T.CompletionParams(**session.at(uri, 2, 20))))
    items = {i.label: i for i in result.items}
    assert items["InCrosswalk"].kind == T.CompletionItemKind.Function
    assert items["InCrosswalk"].detail == "InCrosswalk(pedestrian)"
    assert items["pedestrian"].kind == T.CompletionItemKind.Class
    assert "Yield" in items and "Vehicle" in items


def test_formatting_is_one_whole_document_edit_and_none_on_a_syntax_error(
        session: Session) -> None:
    uri = session.open("rules/main.rules", RULES)
    options = T.FormattingOptions(tab_size=2, insert_spaces=True)
    edits = session.run(session.client.text_document_formatting_async(
        T.DocumentFormattingParams(T.TextDocumentIdentifier(uri), options)))
    want = format_source(Source.of("main.rules", RULES))
    assert "y.   Vehicle" not in want
    assert [(e.range, e.new_text) for e in edits] == [
        (T.Range(T.Position(0, 0), T.Position(RULES.count("\n"), 0)), want)]
    session.change(uri, want)
    edits = session.run(session.client.text_document_formatting_async(
        T.DocumentFormattingParams(T.TextDocumentIdentifier(uri), options)))
    assert edits is not None and list(edits) == []
    session.change(uri, RULES.replace("fol forall x, y. Vehicle", "fol forall x, y Vehicle"))
    edits = session.run(session.client.text_document_formatting_async(
        T.DocumentFormattingParams(T.TextDocumentIdentifier(uri), options)))
    assert edits is None


def test_the_pre_commit_hooks_run_lint_and_fmt_check(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from golsc_rules.cli.main import app

    hooks = {h["id"]: h for h in yaml.safe_load(
        (REPO / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))}
    assert set(hooks) == {"golsc-rules-lint", "golsc-rules-fmt"}
    for name, text in (("vocab/core.vocab", VOCAB), ("rules/main.rules", RULES)):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text, encoding="utf-8")
    runner = CliRunner()

    def run(hook: str, *args: str) -> int:
        words = shlex.split(hooks[hook]["entry"])
        assert words[0] == "golsc-rules"
        return runner.invoke(app, ["--isolated", *words[1:], *args]).exit_code

    assert run("golsc-rules-lint", str(tmp_path)) == 0
    assert hooks["golsc-rules-lint"]["pass_filenames"] is False
    assert run("golsc-rules-fmt", str(tmp_path / "rules/main.rules")) == 1  # would reformat
