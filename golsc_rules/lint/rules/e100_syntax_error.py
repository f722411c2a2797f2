"""E100: a file, formula or sentence does not follow the grammar.

Emitted by `syntax/errors.py`, `syntax/fol.py`; this class documents the code and makes it
selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class InvalidSyntax(LintRule):
    """A file, formula or English sentence does not follow the grammar.

    ## What it catches
    Text the parser cannot read, in a rule file, a vocabulary file, a test file (`*.tests`), an
    English rule sentence or a list of facts:

    - an unexpected character, e.g. `=>` where `->` is meant;
    - an unexpected word or token: a misspelt keyword (`handbok`), a missing operand
      (`A & -> must B(x)`), a field outside a `rule` block;
    - the input ending in the middle of a rule or formula;
    - a modality that does not exist: `may not` and `should not` (the only negated modality is
      `must not`);
    - in an English sentence, a word that no template of the vocabulary allows at that place.

    The location is the first thing the parser could not accept; the help line lists what it
    expected there and, when the unexpected word is close to a keyword, suggests it.

    ## Why it matters
    Nothing of a file that does not parse is loaded: a syntax error in a rule file drops every
    rule of that file (one in an English sentence drops that rule), and one in a vocabulary file
    drops all its declarations, so the rules that use them fail too.

    ## Example
    ```
    rule TS-900 "Stop for a steady red light"
      handbook "Traffic signals > Solid red"
      fol forall x. FacesRed(x) => must Stop(x)
    ```
    `=>` is not an operator, and
    ```
    rule RW-900 "Yield when paths cross"
      handbook "Right-of-way and intersections > Uncontrolled intersection"
      fol forall x, y. PathsCross(x, y) -> may not Yield(x, y)
    ```
    uses a modality that does not exist.

    ## Fix
    Write what the help line expects: `->` for implication, `must not Yield(x, y)` for a
    prohibition, keywords as `docs/language.md` spells them. In English, use the words of the
    templates exactly as the vocabulary's `reads` gives them (see `docs/vocabulary.md`).
    """

    code = "E100"
    name = "syntax-error"
