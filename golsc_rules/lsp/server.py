"""The language server: pygls glue between the protocol and project.py (which corpus, lint
with the open buffers) and symbols.py (hover, declarations, completion). It writes nothing
to standard output but the protocol."""

from __future__ import annotations

import asyncio
from pathlib import Path

from lsprotocol import types as T
from pygls.lsp.server import LanguageServer
from pygls.uris import from_fs_path, to_fs_path

from golsc_rules import __version__
from golsc_rules.errors import Diagnostic, GolscError, Severity, Span
from golsc_rules.lsp import symbols
from golsc_rules.lsp.project import (
    RULES,
    SUFFIXES,
    TESTS,
    Analysis,
    analyse,
    case_diagnostics,
    corpus_files,
)

DEBOUNCE = 0.15  # [s] quiet time after a change before the document is linted again
SOURCE = "golsc-rules"


class RulesServer(LanguageServer):
    """The server, with the latest analysis of each open document."""

    def __init__(self) -> None:
        super().__init__("golsc-rules", __version__,
                         text_document_sync_kind=T.TextDocumentSyncKind.Full)
        self.analyses: dict[str, Analysis] = {}
        self.pending: dict[str, asyncio.Task[None]] = {}
        self.debounce = DEBOUNCE  # [s] the client may set it: initializationOptions.debounce


server = RulesServer()


# ---- positions: the protocol counts UTF-16 units unless the client agreed otherwise -------------
def _encoding(ls: RulesServer) -> str:
    enc = getattr(getattr(ls.protocol, "server_capabilities", None), "position_encoding", None)
    return str(enc.value if isinstance(enc, T.PositionEncodingKind) else enc or "utf-16")


def _units(text: str, encoding: str) -> int:
    if encoding == "utf-32":
        return len(text)
    if encoding == "utf-8":
        return len(text.encode("utf-8"))
    return len(text.encode("utf-16-le")) // 2


def _column(line_text: str, units: int, encoding: str) -> int:
    """The code point column of a protocol column."""
    count = 0
    for i, ch in enumerate(line_text):
        if count >= units:
            return i
        count += _units(ch, encoding)
    return len(line_text)


def _text_of(ls: RulesServer, path: Path) -> str:
    """The buffer of an open document, else the file on disk."""
    uri = from_fs_path(str(path))
    doc = ls.workspace.text_documents.get(uri) if uri else None
    if doc is not None:
        return doc.source
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return ""


def _position(lines: list[str], line: int, col: int, encoding: str) -> T.Position:
    """1-based line and code point column -> a protocol position."""
    text = lines[line - 1] if 0 < line <= len(lines) else ""
    return T.Position(max(line - 1, 0), _units(text[:max(col - 1, 0)], encoding))


def _range(ls: RulesServer, span: Span, path: Path) -> T.Range:
    lines = _text_of(ls, path).split("\n")
    enc = _encoding(ls)
    return T.Range(_position(lines, span.line, span.col, enc),
                   _position(lines, span.end_line, span.end_col, enc))


# ---- diagnostics ------------------------------------------------------------------------------
def _diagnostic(ls: RulesServer, d: Diagnostic, analysis: Analysis, path: Path) -> T.Diagnostic:
    assert d.span is not None
    related = []
    for span in d.related:
        where = analysis.path_of(span)
        if where is not None:
            related.append(T.DiagnosticRelatedInformation(
                T.Location(from_fs_path(str(where)) or "", _range(ls, span, where)), "see here"))
    severity = T.DiagnosticSeverity.Error if d.severity == Severity.ERROR \
        else T.DiagnosticSeverity.Warning
    message = d.message + (f"\nhelp: {d.help}" if d.help else "")
    return T.Diagnostic(_range(ls, d.span, path), message, severity, d.code, source=SOURCE,
                        related_information=related or None)


def _path(uri: str) -> Path | None:
    fs = to_fs_path(uri)
    return Path(fs).resolve() if fs else None


def _open_documents(ls: RulesServer) -> dict[Path, str]:
    out: dict[Path, str] = {}
    for uri, doc in ls.workspace.text_documents.items():
        path = _path(uri)
        if path is not None and path.suffix in SUFFIXES:
            out[path] = doc.source
    return out


def _analysis(ls: RulesServer, uri: str) -> Analysis | None:
    """The corpus of the document, linted with every open buffer (kept for hover and the
    like)."""
    path = _path(uri)
    if path is None or path.suffix not in SUFFIXES:
        return None
    analysis = analyse(corpus_files(path), _open_documents(ls))
    ls.analyses[uri] = analysis
    return analysis


def _of_corpus(path: Path, analysis: Analysis) -> bool:
    """Is the file one the analysis read, or a test file run against its corpus?"""
    if path.suffix == TESTS:
        return corpus_files(path) == analysis.files
    return analysis.files.holds(path)


def _publish(ls: RulesServer, uri: str) -> None:
    """Lint the document's corpus; publish for it and every other open file of that corpus."""
    analysis = _analysis(ls, uri)
    path = _path(uri)
    if analysis is None or path is None:
        return
    targets = {u: p for u in ls.workspace.text_documents
               if (p := _path(u)) is not None and (u == uri or _of_corpus(p, analysis))}
    for target, where in targets.items():
        doc = ls.workspace.text_documents[target]
        if where.suffix == TESTS:
            found = case_diagnostics(analysis, where, doc.source)
        else:
            found = analysis.for_file(where)
        diags = [_diagnostic(ls, d, analysis, where) for d in found]
        if target != uri:
            ls.analyses[target] = analysis
        ls.text_document_publish_diagnostics(
            T.PublishDiagnosticsParams(target, diags, doc.version))


@server.feature(T.INITIALIZE)
def initialize(ls: RulesServer, params: T.InitializeParams) -> None:
    """Read the client's options: `{"debounce": SECONDS}` (0 to 10)."""
    _set_options(ls, params.initialization_options)


def _set_options(ls: RulesServer, options: object) -> None:
    if isinstance(options, dict):
        value = options.get("debounce")
        if isinstance(value, (int, float)) and not isinstance(value, bool) and 0 <= value <= 10:
            ls.debounce = float(value)


@server.feature(T.TEXT_DOCUMENT_DID_OPEN)
def did_open(ls: RulesServer, params: T.DidOpenTextDocumentParams) -> None:
    _publish(ls, params.text_document.uri)


@server.feature(T.TEXT_DOCUMENT_DID_SAVE)
def did_save(ls: RulesServer, params: T.DidSaveTextDocumentParams) -> None:
    _publish(ls, params.text_document.uri)


@server.feature(T.TEXT_DOCUMENT_DID_CHANGE)
async def did_change(ls: RulesServer, params: T.DidChangeTextDocumentParams) -> None:
    """Lint once the author pauses: a burst of keystrokes gives one lint."""
    uri = params.text_document.uri
    earlier = ls.pending.pop(uri, None)
    if earlier is not None:
        earlier.cancel()
    ls.pending[uri] = asyncio.ensure_future(_later(ls, uri))


async def _later(ls: RulesServer, uri: str) -> None:
    await asyncio.sleep(ls.debounce)
    ls.pending.pop(uri, None)
    _publish(ls, uri)


@server.feature(T.TEXT_DOCUMENT_DID_CLOSE)
def did_close(ls: RulesServer, params: T.DidCloseTextDocumentParams) -> None:
    uri = params.text_document.uri
    ls.analyses.pop(uri, None)
    ls.text_document_publish_diagnostics(T.PublishDiagnosticsParams(uri, []))


# ---- hover, definition, completion --------------------------------------------------------------
def _word(ls: RulesServer, params: T.HoverParams | T.DefinitionParams
          ) -> tuple[symbols.Word, Analysis] | None:
    uri = params.text_document.uri
    analysis = ls.analyses.get(uri) or _analysis(ls, uri)
    if analysis is None or analysis.corpus is None:
        return None
    text = ls.workspace.get_text_document(uri).source
    lines = text.split("\n")
    line = params.position.line
    line_text = lines[line] if line < len(lines) else ""
    column = _column(line_text, params.position.character, _encoding(ls))
    word = symbols.word_at(text, line, column)
    return (word, analysis) if word is not None else None


def _word_range(ls: RulesServer, uri: str, word: symbols.Word) -> T.Range:
    line_text = ls.workspace.get_text_document(uri).source.split("\n")[word.line]
    enc = _encoding(ls)
    return T.Range(T.Position(word.line, _units(line_text[:word.start], enc)),
                   T.Position(word.line, _units(line_text[:word.end], enc)))


def _placer(analysis: Analysis) -> symbols.Place:
    """Name a span after the real file, as the command line would show it."""
    from golsc_rules.ir.corpus import display_path

    def place(span: Span) -> str:
        where = analysis.path_of(span)
        return f"{display_path(where) if where else span.path}:{span.line}:{span.col}"

    return place


@server.feature(T.TEXT_DOCUMENT_HOVER)
def hover(ls: RulesServer, params: T.HoverParams) -> T.Hover | None:
    found = _word(ls, params)
    if found is None:
        return None
    word, analysis = found
    assert analysis.corpus is not None
    text = symbols.hover(analysis.corpus, word.text, _placer(analysis))
    if text is None:
        return None
    return T.Hover(T.MarkupContent(T.MarkupKind.Markdown, text),
                   _word_range(ls, params.text_document.uri, word))


@server.feature(T.TEXT_DOCUMENT_DEFINITION)
def definition(ls: RulesServer, params: T.DefinitionParams) -> T.Location | None:
    found = _word(ls, params)
    if found is None:
        return None
    word, analysis = found
    assert analysis.corpus is not None
    span = symbols.declaration(analysis.corpus, word.text)
    where = analysis.path_of(span) if span is not None else None
    if span is None or where is None:
        return None
    return T.Location(from_fs_path(str(where)) or "", _range(ls, span, where))


_KINDS = {"predicate": T.CompletionItemKind.Function, "sort": T.CompletionItemKind.Class}


@server.feature(T.TEXT_DOCUMENT_COMPLETION, T.CompletionOptions(trigger_characters=["(", " "]))
def completion(ls: RulesServer, params: T.CompletionParams) -> T.CompletionList | None:
    uri = params.text_document.uri
    analysis = ls.analyses.get(uri) or _analysis(ls, uri)
    if analysis is None or analysis.corpus is None:
        return None
    items = [T.CompletionItem(c.label, kind=_KINDS[c.kind], detail=c.detail,
                              documentation=c.documentation)
             for c in symbols.completions(analysis.corpus.vocabulary)]
    return T.CompletionList(is_incomplete=False, items=items)


# ---- formatting ---------------------------------------------------------------------------------
@server.feature(T.TEXT_DOCUMENT_FORMATTING)
def formatting(ls: RulesServer, params: T.DocumentFormattingParams) -> list[T.TextEdit] | None:
    """One edit replacing the whole document with `golsc-rules fmt`'s layout; none when the
    file does not parse (or formatting would change its meaning)."""
    from golsc_rules.fmt import format_source
    from golsc_rules.syntax.source import Source

    uri = params.text_document.uri
    path = _path(uri)
    if path is None or path.suffix != RULES:
        return None
    text = ls.workspace.get_text_document(uri).source
    try:
        formatted = format_source(Source.of(str(path), text))
    except GolscError:
        return None
    if formatted == text:
        return []
    lines = text.split("\n")
    end = T.Position(len(lines) - 1, _units(lines[-1], _encoding(ls)))
    return [T.TextEdit(T.Range(T.Position(0, 0), end), formatted)]


def serve() -> None:
    """Speak the protocol on standard input and output until the client says exit."""
    from golsc_rules.ir import cache

    # every lint reads copies in a fresh temporary folder: cache entries would never be hit
    cache.set_enabled(False)
    server.start_io()
