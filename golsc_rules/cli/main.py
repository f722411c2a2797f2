"""`golsc-rules`: lint, fmt, show and list (rule authors); later closure, prove, test, replay."""

from __future__ import annotations

import json
import sys
import traceback
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, Optional

import typer

from golsc_rules import __version__
from golsc_rules.cli.common import (
    EXIT_CLEAN,
    EXIT_FINDINGS,
    EXIT_USAGE,
    SESSION,
    ExtendRulesOpt,
    ExtendVocabOpt,
    RulesOpt,
    VocabOpt,
    configured_rule_paths,
    corpus_choice,
    flag,
    find_rule_or_exit,
    use_colour,
    load_corpus_or_exit,
    plural,
    say_corpus,
    usage_error,
    session_config,
    source_lookup,
)
from golsc_rules.errors import GolscError
from golsc_rules.lint import render as lint_render
from golsc_rules.lint.registry import unknown_selectors
from golsc_rules.lint.runner import LintResult
from golsc_rules.lint.runner import lint as run_lint

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Write, check and use a corpus of formal traffic rules.",
                  context_settings={"help_option_names": ["-h", "--help"]})

_STATE = {"debug": False}


class LintFormat(str, Enum):
    text = "text"
    json = "json"
    sarif = "sarif"
    github = "github"


class RuleForm(str, Enum):
    fol = "fol"
    english = "english"
    json = "json"


PathsArg = Annotated[Optional[list[Path]], typer.Argument(
    help="Rule files or folders (default: the configured corpus, else the bundled California "
    "corpus).", show_default=False)]


def _fail(exc: GolscError, code: int = EXIT_USAGE) -> None:
    for d in exc.diagnostics:
        where = f"{d.span}: " if d.span else ""
        typer.echo(f"{where}{d.code} error: {d.message}", err=True)
        if d.help:
            typer.echo(f"  help: {d.help}", err=True)
    raise typer.Exit(code)


def _count(n: int, word: str) -> str:
    """`1 file`, `2 files`, `0 errors`."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def _split(values: Optional[list[str]]) -> list[str]:
    out: list[str] = []
    for v in values or []:
        out.extend(s.strip() for s in v.split(",") if s.strip())
    return out


def _print_version(value: bool) -> None:
    """Eager: `golsc-rules --version` needs no command."""
    if value:
        typer.echo(f"golsc-rules {__version__}")
        raise typer.Exit(EXIT_CLEAN)


@app.callback()
def main(debug: Annotated[bool, flag("--debug", help="Show tracebacks of internal "
                                             "errors.")] = False,
         version: Annotated[bool, flag("--version", "-V", help="Print the version.",
                                               callback=_print_version, is_eager=True)] = False,
         verbose: Annotated[bool, flag("--verbose", help="Say on standard error which "
                                               "corpus and config file a command read.")]
         = False,
         config: Annotated[Optional[Path], typer.Option(
             "--config", help="Read this golsc-rules.toml or pyproject.toml instead of "
             "looking for one from the working folder up.", show_default=False)] = None,
         isolated: Annotated[bool, flag("--isolated", help="Read no config file.")]
         = False,
         no_cache: Annotated[bool, flag("--no-cache", help="Parse the corpus again "
                                                "instead of reading the user cache (also "
                                                "GOLSC_RULES_NO_CACHE=1).")] = False
         ) -> None:
    """golsc-rules: rules in FOL or structured English, checked and used."""
    from golsc_rules.ir import cache

    _STATE["debug"] = debug
    SESSION.update(verbose=verbose, config_file=config, isolated=isolated, config=None)
    cache.set_enabled(not no_cache)
    del version


@app.command()
def lint(paths: PathsArg = None, vocab: VocabOpt = None, extend_rules: ExtendRulesOpt = None,
         extend_vocab: ExtendVocabOpt = None,
         select: Annotated[Optional[list[str]], typer.Option(
             "--select", metavar="CODES", help="Report only these codes or prefixes "
             "(comma-separated); files that cannot be read or parsed are always reported.")]
         = None,
         ignore: Annotated[Optional[list[str]], typer.Option(
             "--ignore", metavar="CODES",
             help="Do not report these codes or prefixes (comma-separated).")] = None,
         output_format: Annotated[LintFormat, typer.Option(
             "--format", help="Output format.")] = LintFormat.text,
         deep: Annotated[bool, flag("--deep", help="Also run the checks that need Z3.")]
         = False,
         exit_zero: Annotated[bool, flag(
             "--exit-zero", help="Exit 0 even when there are findings.")] = False,
         statistics: Annotated[bool, flag(
             "--statistics", help="Print the number of findings per code instead of the "
             "findings (text or json).")] = False,
         fix: Annotated[bool, flag(
             "--fix", help="Apply the certain fixes (a misspelt predicate with one close "
             "declared name), in files that then lint with fewer errors.")] = False) -> None:
    """Check rule files: syntax, vocabulary, sorts, variables, citations. Exit 1 on findings."""
    config = session_config()
    sel = _split(select) if select is not None else list(config.select or ())
    ign = _split(ignore) if ignore is not None else list(config.ignore or ())
    bad = unknown_selectors(sel + ign)
    if bad:
        typer.echo(f"error: unknown lint code or prefix: {', '.join(bad)}", err=True)
        typer.echo("  help: `golsc-rules rules` lists the codes", err=True)
        raise typer.Exit(EXIT_USAGE)
    if statistics and output_format not in (LintFormat.text, LintFormat.json):
        typer.echo("error: --statistics prints text or json", err=True)
        typer.echo("  help: drop --format, or use --format json", err=True)
        raise typer.Exit(EXIT_USAGE)
    choice = corpus_choice(paths, vocab, extend_rules, extend_vocab)
    ignored_in = config.ignored if config.per_file_ignores else None

    def run() -> LintResult:
        try:
            return run_lint(choice.rule_paths(), choice.vocab_paths(), sel, ign, deep,
                            ignored_in)
        except GolscError as exc:
            say_corpus(choice)
            _fail(exc)
            raise  # unreachable: _fail exits

    result = run()
    say_corpus(choice, result.corpus)
    fixed = _lint_fix(result) if fix else None
    if fixed:
        result = run()
    _lint_report(result, output_format, statistics, fixed)
    raise typer.Exit(EXIT_FINDINGS if result.diagnostics and not exit_zero else EXIT_CLEAN)


def _lint_fix(result: LintResult) -> int:
    """Write the certain fixes; say which files were left as they are, and why (stderr).
    Returns the number of findings fixed."""
    from golsc_rules.lint.fix import plan, write_fixes

    done = write_fixes(plan(result.diagnostics, result.corpus), result.corpus)
    for f in done:
        if not f.written:
            renames = ", ".join(f"{e.old} -> {e.new}" for e in f.edits)
            typer.echo(f"{f.path}: not fixed ({renames}): {f.reason}", err=True)
    return sum(len(f.edits) for f in done if f.written)


def _lint_report(result: LintResult, output_format: LintFormat, statistics: bool,
                 fixed: int | None) -> None:
    """The findings (or their statistics) in the format asked for; in text, then how many
    have a fix (unless --fix ran: `fixed` is None without it) and the summary line last."""
    from golsc_rules.lint.fix import fixable

    can_fix = fixable(result.diagnostics, result.corpus)
    if statistics:
        _lint_statistics(result, output_format, {d.code for d in can_fix})
    else:
        _lint_findings(result, output_format)
    if output_format is not LintFormat.text:
        if fixed:
            typer.echo(f"fixed {plural(fixed, 'finding')}", err=True)
        return
    if fixed:
        typer.echo(f"fixed {plural(fixed, 'finding')}")
    if can_fix and fixed is None:
        typer.echo(f"{plural(len(can_fix), 'finding')} fixable with `golsc-rules lint --fix`")
    typer.echo(f"{_count(len(result.corpus.rules), 'rule')} in "
               f"{_count(len(result.corpus.files), 'file')}: "
               f"{_count(result.errors, 'error')}, {_count(result.warnings, 'warning')}")


def _lint_statistics(result: LintResult, output_format: LintFormat, fixable: set[str]) -> None:
    rows = lint_render.statistics(result.diagnostics, fixable)
    if output_format is LintFormat.json:
        typer.echo(lint_render.render_statistics_json(rows))
    elif rows:
        typer.echo(lint_render.render_statistics_text(rows))
        typer.echo("")


def _lint_findings(result: LintResult, output_format: LintFormat) -> None:
    diags = result.diagnostics
    if output_format is LintFormat.text and diags:
        colour = use_colour(sys.stdout)
        typer.echo(lint_render.render_text(diags, source_lookup(result.corpus), colour=colour),
                   color=colour)
        typer.echo("")
    elif output_format is LintFormat.json:
        typer.echo(lint_render.render_json(diags))
    elif output_format is LintFormat.sarif:
        typer.echo(lint_render.render_sarif(diags))
    elif output_format is LintFormat.github and diags:
        typer.echo(lint_render.render_github(diags))


@app.command()
def fmt(paths: PathsArg = None,
        check: Annotated[bool, flag("--check", help="Change nothing; exit 1 if a file "
                                            "would be reformatted.")] = False,
        diff: Annotated[bool, flag("--diff", help="Change nothing; print a unified diff "
                                           "of what would change and exit 1 if a file would "
                                           "be reformatted.")] = False) -> None:
    """Rewrite rule files in the canonical layout (atomically, only if the rules stay the same)."""
    from golsc_rules.fmt import format_path, unified_diff, write_atomically
    from golsc_rules.ir.corpus import display_path, find_files

    targets = find_files(paths or configured_rule_paths(), ".rules")
    for p in paths or []:
        if not p.exists():
            _fail(GolscError(_usage(f"no such file or folder: {p}")))
    if not targets:
        _fail(GolscError(_usage("no .rules files found")))
    changed = failed = 0
    for path in targets:
        name = display_path(path)
        try:
            res = format_path(path, name)
        except GolscError as exc:
            failed += 1
            for d in exc.diagnostics:
                typer.echo(f"{d.span or name}: {d.code} error: {d.message}", err=True)
                if d.help:
                    typer.echo(f"  help: {d.help}", err=True)
            continue
        if res.changed:
            changed += 1
            if diff:
                typer.echo(unified_diff(res, name), nl=False)
            elif check:
                typer.echo(f"would reformat {name}")
            else:
                write_atomically(path, res.formatted)
                typer.echo(f"reformatted {name}")
    verb = "would be reformatted" if check or diff else "reformatted"
    # under --diff, standard output is only the patch
    typer.echo(f"{plural(changed, 'file')} {verb}, "
               f"{len(targets) - changed - failed} unchanged, {failed} could not be parsed",
               err=diff)
    raise typer.Exit(EXIT_FINDINGS if failed or ((check or diff) and changed) else EXIT_CLEAN)


def _usage(message: str):  # type: ignore[no-untyped-def]
    from golsc_rules.errors import error
    return error("E110", message, None, "check the path")


@app.command()
def show(rule_id: Annotated[str, typer.Argument(help="A rule id, e.g. RW-008.")],
         as_: Annotated[RuleForm, typer.Option("--as", help="How to print the rule.")]
         = RuleForm.fol,
         paths: RulesOpt = None, vocab: VocabOpt = None, extend_rules: ExtendRulesOpt = None,
         extend_vocab: ExtendVocabOpt = None) -> None:
    """Print one rule in FOL, in structured English, or as JSON."""
    from golsc_rules.render.english import rule_sentence
    from golsc_rules.render.fol import rule_text

    # read, not linted: errors exit 2, except R406, whose help sends the author here to
    # compare the English form with the FOL one (the reference, docs/cli.md)
    corpus = load_corpus_or_exit(paths, vocab, ("R406",), extend_rules, extend_vocab)
    rule = find_rule_or_exit(corpus, rule_id, bool(paths or extend_rules))
    try:
        english = rule_sentence(corpus.vocabulary, rule.logic)
    except GolscError:
        english = None
    if as_ is RuleForm.json:
        typer.echo(json.dumps(_rule_json(rule, english), indent=2, ensure_ascii=False))
        return
    typer.echo(f"{rule.id}  {rule.title}")
    typer.echo(f"  handbook: {rule.citation.handbook}")
    if rule.citation.statutes:
        typer.echo(f"  statute:  {', '.join(rule.citation.statutes)}")
    if rule.span is not None:
        typer.echo(f"  defined:  {rule.span}")
    text = rule_text(rule.logic) if as_ is RuleForm.fol else english
    if text is None:
        typer.echo("error: this rule has no English form (it uses -> or <-> in a condition)",
                   err=True)
        raise typer.Exit(EXIT_FINDINGS)
    typer.echo(text)


def _rule_json(rule, english):  # type: ignore[no-untyped-def]
    from golsc_rules.render.fol import rule_text
    return {"id": rule.id, "title": rule.title, "handbook": rule.citation.handbook,
            "statutes": list(rule.citation.statutes), "source": rule.citation.source,
            "note": rule.citation.note,
            "modalities": [m.value for m in rule.logic.modalities],
            "variables": dict(rule.sorts), "fol": rule_text(rule.logic), "english": english,
            "location": str(rule.span) if rule.span else None}


class ListFormat(str, Enum):
    text = "text"
    json = "json"


ListFormatOpt = Annotated[ListFormat, typer.Option("--format", help="Output format.")]


@app.command("list")
def list_rules(section: Annotated[Optional[str], typer.Option(
                   "--section", help="Only rules whose handbook citation starts with this "
                   "(case-insensitive).")] = None,
               paths: RulesOpt = None, vocab: VocabOpt = None,
               extend_rules: ExtendRulesOpt = None, extend_vocab: ExtendVocabOpt = None,
               output_format: ListFormatOpt = ListFormat.text) -> None:
    """List the rules: id, modality, title and handbook section."""
    # read, not linted: errors exit 2
    corpus = load_corpus_or_exit(paths, vocab, (), extend_rules, extend_vocab)
    rules = [r for r in corpus.rules
             if section is None or r.citation.handbook.lower().startswith(section.lower())]
    if section is not None and not rules:
        chapters = "; ".join(corpus.chapters)
        typer.echo(f"error: no rule cites a section starting with {section!r}", err=True)
        typer.echo(f"  help: the chapters are: {chapters}", err=True)
        raise typer.Exit(EXIT_USAGE)
    if output_format is ListFormat.json:
        typer.echo(json.dumps([_list_json(r) for r in rules], indent=2, ensure_ascii=False))
        return
    for r in rules:
        modal = "/".join(m.words for m in r.logic.modalities)
        typer.echo(f"{r.id:<9} {modal:<9} {r.title}  [{r.citation.handbook}]")
    typer.echo(_count(len(rules), "rule"))


def _list_json(r) -> dict[str, object]:  # type: ignore[no-untyped-def]
    """One rule of `list --format json`: what the text line shows, and where it is."""
    return {"id": r.id, "modality": [m.words for m in r.logic.modalities], "title": r.title,
            "handbook": r.citation.handbook, "path": r.span.path if r.span else None,
            "line": r.span.line if r.span else None}


class FactSyntax(str, Enum):
    english = "english"
    fol = "fol"


@app.command()
def facts(file: Annotated[Path, typer.Argument(help="A scene description: English fact "
                                               "sentences, or comma-separated FOL literals.")],
          syntax: Annotated[FactSyntax, typer.Option("--syntax", help="How the file is written.")]
          = FactSyntax.english,
          as_: Annotated[RuleForm, typer.Option("--as", help="How to print the facts.")]
          = RuleForm.fol,
          vocab: VocabOpt = None, extend_vocab: ExtendVocabOpt = None) -> None:
    """Parse a scene description into its ground facts (checked against the vocabulary).
    Exit 1 when the description has errors, 2 when it or the vocabulary cannot be read."""
    from golsc_rules.cli.common import load_vocabulary_or_exit
    from golsc_rules.ir.corpus import display_path
    from golsc_rules.ir.facts import from_english, from_fol
    from golsc_rules.lint.render import render_text
    from golsc_rules.render.english import condition_text
    from golsc_rules.syntax.english import parse_english_facts
    from golsc_rules.syntax.fol import parse_literals
    from golsc_rules.syntax.source import read_source

    vocabulary, english = load_vocabulary_or_exit(vocab, extend_vocab)
    try:
        src = read_source(file, display_path(file))
    except GolscError as exc:  # unreadable: bad input, not a finding about the scene
        typer.echo(render_text(exc.diagnostics, lambda p: None), err=True)
        raise typer.Exit(EXIT_USAGE) from None
    try:
        if syntax is FactSyntax.english:
            lits, diags = from_english(parse_english_facts(english, vocabulary, src), vocabulary)
        else:
            lits, diags = from_fol(parse_literals(src), vocabulary)
    except GolscError as exc:
        typer.echo(render_text(exc.diagnostics, lambda p: src), err=True)
        raise typer.Exit(EXIT_FINDINGS) from None
    if diags:
        typer.echo(render_text(diags, lambda p: src), err=True)
        raise typer.Exit(EXIT_FINDINGS)
    if as_ is RuleForm.json:  # a scene object `closure`, `prove --facts` and `export` read
        from golsc_rules.ir.scene import scene_json
        typer.echo(json.dumps(scene_json(vocabulary, list(lits)), indent=2))
    elif as_ is RuleForm.english:
        from golsc_rules.ir import formula as F
        for x in lits:
            node = F.Modal(x.modality, x.atom) if x.modality else (
                F.Not(x.atom) if x.negated else x.atom)
            typer.echo(condition_text(vocabulary, node) + ".")
    else:
        for x in lits:
            typer.echo(str(x))


@app.command("rules")
def lint_rules(code: Annotated[Optional[str], typer.Argument(
                   help="A lint code, e.g. Q303: print its documentation.",
                   show_default=False)] = None,
               output_format: ListFormatOpt = ListFormat.text) -> None:
    """List the lint codes with their names and summaries, or document one code."""
    from golsc_rules.lint.registry import all_rules

    registry = all_rules()
    if code is not None:
        _lint_code(registry, code, output_format)
        return
    if output_format is ListFormat.json:
        typer.echo(json.dumps([_code_json(cls) for cls in registry.values()], indent=2))
        return
    for name, cls in registry.items():
        typer.echo(f"{name}  {cls.severity.value:<7} {cls.name:<32} {cls.summary()}")


def _code_json(cls) -> dict[str, object]:  # type: ignore[no-untyped-def]
    return {"code": cls.code, "name": cls.name, "severity": cls.severity.value,
            "summary": cls.summary(), "deep": bool(cls.deep)}


def _lint_code(registry: dict[str, Any], code: str, output_format: ListFormat) -> None:
    """`rules CODE`: the code's page (the text of docs/lint/CODE.md, made from the rule's
    docstring, so an installed command needs no docs folder)."""
    import difflib

    from golsc_rules.reference import GENERATED, lint_page

    cls = registry.get(code.upper())
    if cls is None:
        near = difflib.get_close_matches(code.upper(), list(registry), n=3)
        usage_error(f"no lint code {code}" + (f"; did you mean {', '.join(near)}?" if near
                                              else ""),
                    "`golsc-rules rules` lists every code")
    page = lint_page(cls).replace(GENERATED, "").replace("[All lint codes](index.md)", "")
    page = page.rstrip() + "\n"
    if output_format is ListFormat.json:
        typer.echo(json.dumps({**_code_json(cls), "doc": page}, indent=2))
    else:
        typer.echo(page, nl=False)


# Commands of the back-end layers, each module registering its commands on `app`.
_COMMAND_MODULES = ("golsc_rules.cli.closure_cmd", "golsc_rules.cli.prove_cmd",
                    "golsc_rules.cli.test_cmd", "golsc_rules.cli.comm_cmd",
                    "golsc_rules.cli.replay_cmd", "golsc_rules.cli.lsp_cmd",
                    "golsc_rules.cli.report_cmd")


def _register_commands() -> None:
    import importlib
    import importlib.util

    for name in _COMMAND_MODULES:
        if importlib.util.find_spec(name) is not None:
            importlib.import_module(name).register(app)


_register_commands()


def run() -> None:
    """Entry point: user mistakes exit 1 or 2 with a message; tracebacks only with --debug."""
    try:
        app(standalone_mode=True)
    except SystemExit:
        raise
    except GolscError as exc:
        for d in exc.diagnostics:
            print(f"{d.span or ''} {d.code} error: {d.message}".strip(), file=sys.stderr)
        sys.exit(EXIT_USAGE)
    except Exception as exc:  # an internal error, reported as such
        if _STATE["debug"] or "--debug" in sys.argv:
            traceback.print_exc()
        else:
            print(f"internal error: {type(exc).__name__}: {exc} (run with --debug for the "
                  "traceback, and please report it)", file=sys.stderr)
        sys.exit(EXIT_USAGE)
