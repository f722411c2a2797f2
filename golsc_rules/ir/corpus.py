"""Load a corpus: vocabulary files, rule files (FOL and English), into checked IR rules."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, GolscError, error
from golsc_rules.ir.cache import cached
from golsc_rules.ir.build import build_rule_logic
from golsc_rules.ir.priority import Priorities, build_priorities
from golsc_rules.ir.rules import Citation, Rule, RuleLogic
from golsc_rules.ir.vocabulary import Vocabulary, build_vocabulary
from golsc_rules.resources import corpus_dir
from golsc_rules.syntax import ast
from golsc_rules.syntax.english import EnglishGrammar, build_english, parse_english_rule
from golsc_rules.syntax.fol import parse_rules_file_recovering
from golsc_rules.syntax.source import Source, read_source


@dataclass(frozen=True)
class RuleFile:
    path: str
    source: Source
    tree: ast.AFile | None


@dataclass(frozen=True)
class Corpus:
    """A loaded corpus: its vocabulary, its checked rules and the files they came from."""

    vocabulary: Vocabulary
    rules: tuple[Rule, ...]
    files: tuple[RuleFile, ...]
    chapters: tuple[str, ...]
    english: EnglishGrammar | None
    ast_rules: tuple[tuple[ast.ARule, RuleFile], ...]
    # the rules brought no vocabulary and use the bundled one: its usage is not theirs to check
    borrowed_vocabulary: bool = False
    # the `priority` declarations of the rule files (golsc_rules/ir/priority.py)
    priorities: Priorities = Priorities()

    def rule(self, rule_id: str) -> Rule | None:
        return next((r for r in self.rules if r.id == rule_id), None)

    def source(self, path: str) -> Source | None:
        return next((f.source for f in self.files if f.path == path), None)


def display_path(path: Path) -> str:
    """A path as the user should see it: relative to the working folder when inside it."""
    try:
        rel = os.path.relpath(path.resolve(), Path.cwd())
    except ValueError:
        return str(path)
    return rel if not rel.startswith("..") else str(path.resolve())


def find_files(paths: list[Path], suffix: str) -> list[Path]:
    """Files with the suffix: the paths given, or those found below given folders, sorted."""
    out: list[Path] = []
    for p in paths:
        if p.is_dir():
            out.extend(sorted(q for q in p.rglob(f"*{suffix}") if q.is_file()))
        elif p.suffix == suffix:
            out.append(p)
    return list(dict.fromkeys(out))


def load_chapters(paths: list[Path]) -> tuple[str, ...]:
    files = [p / "handbook-chapters.txt" for p in paths if (p / "handbook-chapters.txt").is_file()]
    if not files:
        files = [corpus_dir() / "handbook-chapters.txt"]
    chapters: list[str] = []
    for f in files:
        for line in f.read_text(encoding="utf-8").splitlines():
            line = line.strip()
            if line and not line.startswith("#"):
                chapters.append(line)
    return tuple(dict.fromkeys(chapters))


@cached  # a fresh command on unchanged files skips the parsers (ir/cache.py)
def load_corpus(paths: list[Path] | None = None, vocab_paths: list[Path] | None = None
                ) -> tuple[Corpus, list[Diagnostic]]:
    """Load rule files and their vocabulary; never raises for problems in the user's files."""
    paths = paths or [corpus_dir()]
    for p in [*paths, *(vocab_paths or [])]:
        if not p.exists():
            raise GolscError(error("E110", f"no such file or folder: {p}", None,
                                   "check the path"))
    vocab_files = find_files(vocab_paths, ".vocab") if vocab_paths else find_files(paths, ".vocab")
    borrowed = not vocab_files
    if borrowed:
        vocab_files = find_files([corpus_dir()], ".vocab")
    diags: list[Diagnostic] = []
    vocab, vdiags = build_vocabulary(vocab_files, {p: display_path(p) for p in vocab_files})
    diags.extend(vdiags)
    english: EnglishGrammar | None = None
    try:
        english = build_english(vocab)
    except GolscError as exc:
        diags.extend(exc.diagnostics)
    rule_paths = [p for p in paths if p.is_file() and p.suffix != ".vocab"]
    rule_paths += find_files([p for p in paths if p.is_dir()], ".rules")
    if not rule_paths and not find_files(paths, ".vocab"):
        raise GolscError(error("E110", f"no .rules files found in {', '.join(map(str, paths))}",
                               None, "pass rule files or a folder that holds some"))
    files, rules, ast_rules = [], [], []
    for path in dict.fromkeys(rule_paths):
        rf, file_diags = _load_file(path)
        diags.extend(file_diags)
        files.append(rf)
        if rf.tree is None:
            continue
        for a in rf.tree.rules:
            ast_rules.append((a, rf))
            rule, rdiags = build_rule(a, rf.source, vocab, english)
            diags.extend(rdiags)
            if rule is not None:
                rules.append(rule)
    priorities, pdiags = build_priorities(
        [d for f in files if f.tree is not None for d in f.tree.priorities],
        [a.rule_id for a, _ in ast_rules])
    diags.extend(pdiags)
    chapters = load_chapters([p if p.is_dir() else p.parent for p in paths])
    return Corpus(vocab, tuple(rules), tuple(files), chapters, english, tuple(ast_rules),
                  borrowed, priorities), diags


def _load_file(path: Path) -> tuple[RuleFile, list[Diagnostic]]:
    name = display_path(path)
    try:
        src = read_source(path, name)
    except GolscError as exc:
        return RuleFile(name, Source.of(name, ""), None), exc.diagnostics
    if not src.text.strip():
        return (RuleFile(name, src, None),
                [error("E103", "file is empty: it holds no rules", src.span(0, 0),
                       "add a `rule` block, or remove the file")])
    try:
        tree, syntax = parse_rules_file_recovering(src)
    except GolscError as exc:
        return RuleFile(name, src, None), exc.diagnostics
    if syntax:  # the blocks after a syntax error are still checked
        return RuleFile(name, src, tree), syntax
    if not tree.rules and not tree.priorities:
        return (RuleFile(name, src, tree),
                [error("E103", "file holds no rules, only comments", src.span(0, 0),
                       "add a `rule` block, or remove the file")])
    return RuleFile(name, src, tree), []


def build_rule(a: ast.ARule, src: Source, vocab: Vocabulary, english: EnglishGrammar | None
               ) -> tuple[Rule | None, list[Diagnostic]]:
    """Check one parsed rule block; the FOL form is the reference when both forms are given."""
    diags: list[Diagnostic] = []
    forms: list[tuple[str, RuleLogic | None, tuple[tuple[str, str], ...]]] = []
    for rf in a.fol:
        logic, sorts, d = build_rule_logic(rf, vocab)
        diags.extend(d)
        forms.append(("fol", logic, sorts))
    for s in a.english:
        if english is None:
            continue
        try:
            rf = parse_english_rule(english, vocab, src, s.content_start, s.span.end - 1)
        except GolscError as exc:
            diags.extend(exc.diagnostics)
            forms.append(("english", None, ()))
            continue
        logic, sorts, d = build_rule_logic(rf, vocab)
        diags.extend(d if not a.fol else [x for x in d if x.code not in _FOL_REPORTS])
        forms.append(("english", logic, sorts))
    if not a.fol and not a.english:
        diags.append(error("R412", f"rule {a.rule_id} has no formula", a.id_span,
                           "add `fol FORMULA` or `english \"SENTENCE\"`"))
    if any(logic is None for _, logic, _ in forms) or not forms:
        return None, diags
    ref = forms[0]
    for kind, logic, _ in forms[1:]:
        if logic != ref[1]:
            span = a.english[0].span if kind == "english" else a.fol[-1].span
            what = "English and FOL forms" if kind == "english" else "two FOL forms"
            diags.append(error(
                "R406", f"the {what} of {a.rule_id} disagree", span,
                "make both state the same conditions in the same order; "
                f"`golsc-rules show {a.rule_id} --as english` renders the FOL form "
                f"(with `--extend-rules {src.path}` when the file is not in the corpus)"))
    citation = Citation(a.handbook[0].value if a.handbook else "",
                        tuple(s.value for s in a.statutes),
                        a.sources[0].value if a.sources else None,
                        a.notes[0].value if a.notes else None)
    rule = Rule(a.rule_id, a.title.value, citation, ref[1], ref[2], a.span,  # type: ignore[arg-type]
                tuple(k for k, _, _ in forms))
    return rule, diags


# Variable findings the FOL form already reports for the same rule.
_FOL_REPORTS = frozenset({"Q303"})
