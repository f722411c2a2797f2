"""E104: a formula or sentence is nested too deeply.

Emitted by `syntax/english.py`, `syntax/fol.py`, `syntax/source.py`; this class documents the
code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class NestingTooDeep(LintRule):
    """A formula or English sentence is nested too deeply to be parsed safely.

    ## What it catches
    - more than 64 levels of nested parentheses in a rule file, a formula or a fact list
      (counted outside strings and comments, before the file is parsed);
    - a formula or English sentence so deeply nested that building its tree would exhaust the
      parser's recursion (English sentences are not counted against the 64 levels; they fail
      when the nesting runs into the hundreds).

    ## Why it matters
    The limit protects the tools from pathological or generated input, which would otherwise
    crash them; no rule of the handbook needs more than a few levels.

    ## Example
    A rule file whose formula has 65 opening parentheses around one atom:
    `fol forall x. (((…(FacesRed(x))…))) -> must Stop(x)`.

    ## Fix
    Flatten the formula: `&` and `|` take any number of operands, so `(A & (B & (C & D)))` is
    `A & B & C & D`; drop parentheses that group nothing.
    """

    code = "E104"
    name = "nesting-too-deep"
