"""The canonical layout of rule files (`golsc-rules fmt`): printed from the AST, comments kept."""

from __future__ import annotations

import dataclasses
import textwrap

from golsc_rules.syntax import ast

WIDTH = 96  # [characters] a formatted line's target length
INDENT = "  "
CONT = " " * 8

_MODAL = {"must": "must", "must_not": "must not", "may": "may", "should": "should"}
_LEVEL = {ast.AIff: 1, ast.AImplies: 2, ast.AOr: 3, ast.AAnd: 4}


def _atom(a: ast.AAtom) -> str:
    return f"{a.name}({', '.join(n.text for n in a.args)})"


def formula(f: ast.AFormula) -> str:
    """An AST formula in canonical FOL; parses back to an equal AST."""
    if isinstance(f, ast.AAtom):
        return _atom(f)
    if isinstance(f, ast.AModal):
        return f"{_MODAL[f.modality]} {_atom(f.atom)}"
    if isinstance(f, ast.ANot):
        return "~" + _wrap(f.arg, 5)
    if isinstance(f, ast.AAnd):
        return " & ".join(_wrap(a, 4, True) for a in f.args)
    if isinstance(f, ast.AOr):
        return " | ".join(_wrap(a, 3, True) for a in f.args)
    if isinstance(f, ast.AImplies):
        return f"{_wrap(f.left, 2, True)} -> {_wrap(f.right, 2)}"
    if isinstance(f, ast.AIff):
        return f"{_wrap(f.left, 1, True)} <-> {_wrap(f.right, 1, True)}"
    return f"{f.kind} {', '.join(n.text for n in f.names)}. {formula(f.body)}"


def _wrap(f: ast.AFormula, parent: int, strict: bool = False) -> str:
    level = _LEVEL.get(type(f), 0 if isinstance(f, ast.AQuant) else 6)
    text = formula(f)
    return f"({text})" if level < parent or (strict and level == parent) else text


def _pieces(rf: ast.ARuleFormula) -> list[str]:
    """The breakable pieces of a rule formula: prefix + first conjunct, conjuncts, head, unless."""
    f, prefix = rf.formula, ""
    if isinstance(f, ast.AQuant) and f.kind == "forall":
        prefix = f"forall {', '.join(n.text for n in f.names)}. "
        f = f.body
    if not isinstance(f, ast.AImplies):
        pieces = [prefix + formula(f)]
    else:
        body = f.left
        conj = [_wrap(a, 4, True) for a in body.args] if isinstance(body, ast.AAnd) \
            else [_wrap(body, 2, True)]
        pieces = [prefix + conj[0]] + ["& " + c for c in conj[1:]] + ["-> " + _wrap(f.right, 2)]
    if rf.unless is not None:
        u = rf.unless
        if isinstance(u, (ast.AOr, ast.AAnd)):
            op, level = ("| ", 3) if isinstance(u, ast.AOr) else ("& ", 4)
            parts = [_wrap(a, level, True) for a in u.args]
            pieces.append("unless " + parts[0])
            pieces.extend(op + p for p in parts[1:])
        else:
            pieces.append("unless " + formula(u))
    return pieces


def rule_formula(rf: ast.ARuleFormula, lead: str) -> str:
    """`lead` + the formula, filled to WIDTH, continuation lines indented."""
    lines, current = [], lead
    for piece in _pieces(rf):
        if current.strip() and len(current) + 1 + len(piece) > WIDTH and current != lead:
            lines.append(current)
            current = CONT + piece
        else:
            current = current + ("" if current == lead else " ") + piece
    lines.append(current)
    return "\n".join(lines)


def english(value: str, lead: str) -> str:
    words = " ".join(value.split())
    body = textwrap.wrap(f'{lead}"{words}"', width=WIDTH, subsequent_indent=CONT,
                         break_long_words=False, break_on_hyphens=False)
    return "\n".join(body)


def _comments_between(comments: tuple[ast.Comment, ...], start: int, end: int) -> list[str]:
    """The comments in [start, end), with one blank line where the source had blank lines."""
    out: list[str] = []
    last_line = None
    for c in comments:
        if start <= c.span.start < end:
            if last_line is not None and c.span.line > last_line + 1:
                out.append("")
            out.append(c.text)
            last_line = c.span.line
    return out


def _is_trailing(c: ast.Comment, text: str) -> bool:
    """A comment after code on its line (`fol ... -> must Stop(x)  # noqa: Q303`)."""
    line_start = text.rfind("\n", 0, c.span.start) + 1
    return bool(text[line_start:c.span.start].strip())


# Trailing comments of one block: (first source line of a printed piece, its comments by line).
Trailing = dict[int, str]


def _attach(lines: list[str], first_line: int, trailing: Trailing
            ) -> tuple[list[str], list[str]]:
    """Put each trailing comment back at the end of the printed line that stands where its
    source line stood in the piece (the k-th line stays the k-th, else the last one, else the
    nearest free one). Returns the lines and the comments left over (more comments than
    printed lines): those go on lines of their own."""
    out = list(lines)
    free = list(range(len(out)))
    left: list[str] = []
    for line, comment in sorted(trailing.items()):
        if not free:
            left.append(comment)
            continue
        want = min(max(line - first_line, 0), len(out) - 1)
        k = min(free, key=lambda i: (abs(i - want), i))
        free.remove(k)
        out[k] = f"{out[k]}  {comment}"
    return out, left


def _pieces_trailing(starts: list[int], trailing: Trailing) -> dict[int, Trailing]:
    """Each trailing comment goes to the piece (block header or field) whose first source line
    is the last one at or before the comment's line; `starts` are those first lines."""
    found: dict[int, Trailing] = {}
    for line, comment in trailing.items():
        owner = max((s for s in starts if s <= line), default=min(starts))
        found.setdefault(owner, {})[line] = comment
    return found


def format_file(tree: ast.AFile, text: str) -> str:
    """The whole file in canonical layout; every comment is kept: a comment on its own line
    on a line of its own, a trailing comment at the end of its line."""
    trailing = [c for c in tree.comments if _is_trailing(c, text)]
    own = tuple(c for c in tree.comments if c not in trailing)
    out: list[str] = []
    pos = 0
    items: list[ast.ARule | ast.APriority] = sorted((*tree.rules, *tree.priorities),
                                                    key=lambda i: i.span.start)
    for r in items:
        lead = _comments_between(own, pos, r.span.start)
        if out and not (isinstance(r, ast.APriority) and _follows_priority(out, lead)):
            out.append("")
        out.extend(lead)
        mine = [c for c in trailing if r.span.line <= c.span.line <= r.span.end_line]
        out.extend(_block_lines(r, own, mine))
        pos = r.span.end
    tail = _comments_between(own, pos, len(text) + 1)
    if tail:
        if out:
            out.append("")
        out.extend(tail)
    return "\n".join(out) + "\n"


def _block_lines(r: ast.ARule | ast.APriority, own: tuple[ast.Comment, ...],
                 trailing: list[ast.Comment]) -> list[str]:
    """A rule or priority block with its trailing comments at the ends of lines; when that
    would change the order of the block's comments (fields put in canonical order, a comment
    line after a trailing comment), every comment on a line of its own, in source order."""
    by_line = {c.span.line: c.text for c in trailing}
    lines = _plain_block(r, own, by_line)
    if not trailing:
        return lines
    inner = [c for c in own if r.span.start <= c.span.start <= r.span.end]
    expected = [c.text for c in sorted((*inner, *trailing), key=lambda c: c.span.start)]
    if _comment_texts("\n".join(lines)) == expected:
        return lines
    # a comment ending the block's last line lies after its span: count it in, at the end
    inside = [c if c.span.start <= r.span.end else
              dataclasses.replace(c, span=dataclasses.replace(c.span, start=r.span.end))
              for c in trailing]
    merged = tuple(sorted((*own, *inside), key=lambda c: c.span.start))
    return _plain_block(r, merged, {})


def _plain_block(r: ast.ARule | ast.APriority, own: tuple[ast.Comment, ...],
                 by_line: Trailing) -> list[str]:
    if isinstance(r, ast.APriority):
        printed, left = _attach(priority_lines(r), r.span.line, by_line)
        return [*_comments_between(own, r.span.start, r.span.end), *left, *printed]
    return _rule_lines(r, own, by_line)


def _comment_texts(text: str) -> list[str]:
    from golsc_rules.syntax.fol import collect_comments
    from golsc_rules.syntax.source import Source

    return [c.text for c in collect_comments(Source.of("", text))]


def _follows_priority(out: list[str], lead: list[str]) -> bool:
    """Consecutive priority declarations stay together, one a line."""
    return not lead and bool(out) and out[-1].startswith("priority ")


def priority_lines(p: ast.APriority) -> list[str]:
    """`priority A > B > (C, D)`, filled to WIDTH (a line breaks before a `>` or after a
    group's comma), then its note."""
    pieces: list[str] = []
    for i, group in enumerate(p.groups):
        lead = "priority " if i == 0 else "> "
        if len(group) == 1:
            pieces.append(lead + group[0])
            continue
        words = [f"{rid}," for rid in group[:-1]] + [f"{group[-1]})"]
        pieces.append(f"{lead}({words[0]}")
        pieces.extend(words[1:])
    lines, current = [], pieces[0]
    for piece in pieces[1:]:
        if len(current) + 1 + len(piece) > WIDTH:
            lines.append(current)
            current = CONT + piece
        else:
            current += " " + piece
    lines.append(current)
    if p.note is not None:
        lines.append(f'{INDENT}note "{p.note.value}"')
    return lines


def _rule_lines(r: ast.ARule, comments: tuple[ast.Comment, ...],
                trailing: Trailing | None = None) -> list[str]:
    fields: list[tuple[int, str]] = []
    first_lines: dict[int, int] = {}  # a field's start offset -> its first source line
    for key in ("handbook", "statutes", "sources", "notes"):
        word = {"statutes": "statute", "sources": "source", "notes": "note"}.get(key, key)
        for s in getattr(r, key):
            fields.append((s.span.start, f'{INDENT}{word} "{s.value}"'))
            first_lines[s.span.start] = s.span.line
    for rf in r.fol:
        fields.append((rf.span.start, rule_formula(rf, f"{INDENT}fol ")))
        first_lines[rf.span.start] = rf.span.line
    for s in r.english:
        fields.append((s.span.start, english(s.value, f"{INDENT}english ")))
        first_lines[s.span.start] = s.span.line
    header = f'rule {r.rule_id} "{r.title.value}"'
    left: list[str] = []
    if trailing:
        fields, header, left = _with_trailing(fields, first_lines, header, r.span.line,
                                              trailing)
    lines = [header]
    pos = r.span.start
    inner = sorted(fields, key=lambda kv: kv[0])
    canonical = _canonical_order(fields)
    for start, text in inner:
        for c in _comments_between(comments, pos, start):
            lines.append(INDENT + c if c else c)
        pos = start
    for c in _comments_between(comments, pos, r.span.end + 1):
        lines.append(INDENT + c if c else c)
    lines.extend(INDENT + c for c in left)
    lines.extend(text for _, text in canonical)
    return lines


def _with_trailing(fields: list[tuple[int, str]], first_lines: dict[int, int], header: str,
                   header_line: int, trailing: Trailing
                   ) -> tuple[list[tuple[int, str]], str, list[str]]:
    """The fields and the header line with their trailing comments put back, and the
    comments left over."""
    # a field's keyword and value may be on lines after the keyword's: its start line is the
    # keyword's, which is where the piece begins
    owners = _pieces_trailing([header_line, *first_lines.values()], trailing)
    printed, left = _attach([header], header_line, owners.get(header_line, {}))
    header = printed[0]
    last_on_line = {first_lines[start]: start for start, _ in sorted(fields)}  # one owner
    out = []
    for start, text in fields:
        line = first_lines[start]
        mine = owners.get(line, {}) if line != header_line and last_on_line[line] == start \
            else {}
        printed, extra = _attach(text.split("\n"), line, mine)
        left.extend(extra)
        out.append((start, "\n".join(printed)))
    return out, header, left


def _canonical_order(fields: list[tuple[int, str]]) -> list[tuple[int, str]]:
    order = ("handbook", "statute", "source", "note", "fol", "english")
    return sorted(fields, key=lambda kv: (order.index(kv[1].split()[0]), kv[0]))
