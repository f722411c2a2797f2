"""`lint --fix`: the fixes that are certain, applied to rule files only when the file then lints
with fewer errors. Today one kind: renaming an unknown predicate (V201) to the one declared name
that is close to it. Only the name's characters change; comments and layout stay as written."""

from __future__ import annotations

import dataclasses
import difflib
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from golsc_rules.errors import Diagnostic, GolscError, Severity
from golsc_rules.ir.corpus import Corpus, RuleFile, build_rule
from golsc_rules.ir.formula import MODAL_PREFIXES
from golsc_rules.ir.priority import build_priorities
from golsc_rules.ir.rules import Rule
from golsc_rules.ir.vocabulary import Vocabulary
from golsc_rules.lint.registry import all_rules
from golsc_rules.syntax.fol import parse_rules_file
from golsc_rules.syntax.source import Source, decode_source

FIXABLE = frozenset({"V201"})
CUTOFF = 0.8  # [similarity ratio] a declared name this close to the typo is a candidate
_PRED = re.compile(r"[A-Z][A-Za-z0-9]*")


@dataclass(frozen=True)
class Edit:
    """Replace `old` by `new` at characters [start, end) of a file, for one diagnostic."""

    path: str
    start: int
    end: int
    old: str
    new: str
    code: str


@dataclass(frozen=True)
class FileFix:
    """What --fix did to one file: the edits written, or why none were."""

    path: str
    edits: tuple[Edit, ...]
    written: bool
    reason: str = ""


def candidates(vocab: Vocabulary, name: str) -> list[str]:
    """Declared atom names (predicates, and modal names of actions like `MustYield`) close
    enough to `name` to be what was meant; a match but for case is the only candidate."""
    names = list(vocab.predicates) + [prefix + a for prefix, _ in MODAL_PREFIXES
                                      for a, p in vocab.predicates.items() if p.kind == "action"]
    same = [n for n in names if n.lower() == name.lower()]
    return same or difflib.get_close_matches(name, names, n=3, cutoff=CUTOFF)


def planned_edit(d: Diagnostic, corpus: Corpus) -> Edit | None:
    """The certain fix of one diagnostic, if it has one: V201 with exactly one candidate, the
    one its help suggests, at a span that holds exactly the unknown name in a rule file."""
    if d.code not in FIXABLE or d.span is None:
        return None
    src = corpus.source(d.span.path)
    if src is None:
        return None
    old = src.text[d.span.start:d.span.end]
    if not _PRED.fullmatch(old) or d.message != f"unknown predicate '{old}'":
        return None
    found = candidates(corpus.vocabulary, old)
    if len(found) != 1 or found[0] != corpus.vocabulary.suggest(old):
        return None
    return Edit(d.span.path, d.span.start, d.span.end, old, found[0], d.code)


def fixable(diags: Sequence[Diagnostic], corpus: Corpus) -> list[Diagnostic]:
    """The diagnostics that have a certain fix (`--fix` still writes it only if `plan`
    accepts the file)."""
    return [d for d in diags if planned_edit(d, corpus) is not None]


def apply_edits(text: str, edits: Sequence[Edit]) -> str:
    """The text with the edits made (they do not overlap: one per diagnostic span)."""
    out, at = [], 0
    for e in sorted(edits, key=lambda e: e.start):
        out.append(text[at:e.start])
        out.append(e.new)
        at = e.end
    out.append(text[at:])
    return "".join(out)


def plan(diags: Sequence[Diagnostic], corpus: Corpus) -> list[FileFix]:
    """Per rule file, the edits to make, checked: with the fixed text, the file must parse and
    the rule files have fewer errors (front end and corpus-wide checks) than as they are.
    Writes nothing."""
    by_path: dict[str, list[Edit]] = {}
    for d in diags:
        edit = planned_edit(d, corpus)
        if edit is not None:
            by_path.setdefault(edit.path, []).append(edit)
    out = []
    for path, edits in sorted(by_path.items()):
        src = corpus.source(path)
        assert src is not None  # planned_edit found it
        fixed = apply_edits(src.text, edits)
        before, after = _errors(corpus, path, src.text), _errors(corpus, path, fixed)
        if after is None or before is None or after >= before:
            out.append(FileFix(path, tuple(edits), False, "the renamed file would not lint "
                               "with fewer errors"))
        else:
            out.append(FileFix(path, tuple(edits), True))
    return out


def write_fixes(fixes: Sequence[FileFix], corpus: Corpus) -> list[FileFix]:
    """Write the accepted fixes, each file atomically and only if it still holds the text
    that was linted (an editor may have saved it since)."""
    from golsc_rules.fmt import write_atomically

    done = []
    for f in fixes:
        src = corpus.source(f.path)
        if not f.written or src is None:
            done.append(f)
            continue
        path = Path(f.path)
        try:
            now = decode_source(path.read_bytes(), f.path).text
        except (OSError, GolscError):
            now = None
        if now != src.text:
            done.append(dataclasses.replace(f, written=False, reason="the file changed while "
                                            "it was linted"))
            continue
        raw = path.read_bytes().decode("utf-8")
        bom = "\ufeff" if raw.startswith("\ufeff") else ""
        write_atomically(path, bom + apply_edits(src.text, f.edits))
        done.append(f)
    return done


def _errors(corpus: Corpus, path: str, text: str) -> int | None:
    """The errors in the rule files when the file at `path` holds `text`: those of its rules
    (the other files' own do not change) and those of the corpus-wide checks (a duplicate
    rule ...) that point into any rule file. Errors in vocabulary files do not count: an
    action no rule concludes (V205) is only checked once some rule builds, so fixing the only
    rule brings them out. None when the text does not parse."""
    src = Source.of(path, text)
    try:
        tree = parse_rules_file(src)
    except GolscError:
        return None
    own: list[Diagnostic] = []
    built: list[Rule] = []
    for a in tree.rules:
        rule, diags = build_rule(a, src, corpus.vocabulary, corpus.english)
        own.extend(diags)
        if rule is not None:
            built.append(rule)
    variant = _with_file(corpus, RuleFile(path, src, tree), built)
    rule_files = {f.path for f in corpus.files}
    wide = [d for cls in all_rules().values()
            if not cls.deep and cls.severity is Severity.ERROR for d in cls().check(variant)
            if d.span is not None and d.span.path in rule_files]
    return sum(d.severity == Severity.ERROR for d in [*own, *wide])


def _with_file(corpus: Corpus, new: RuleFile, rules: list[Rule]) -> Corpus:
    """The corpus with one rule file replaced (its rules, tree and priorities)."""
    files = tuple(new if f.path == new.path else f for f in corpus.files)
    kept = [r for r in corpus.rules if r.span is None or r.span.path != new.path]
    ast_rules = tuple((a, f) for f in files if f.tree is not None for a in f.tree.rules)
    priorities, _ = build_priorities([p for f in files if f.tree is not None
                                      for p in f.tree.priorities],
                                     [a.rule_id for a, _ in ast_rules])
    order = {f.path: i for i, f in enumerate(files)}
    every = sorted([*kept, *rules], key=lambda r: order.get(r.span.path if r.span else "", 0))
    return dataclasses.replace(corpus, files=files, rules=tuple(every), ast_rules=ast_rules,
                               priorities=priorities)
