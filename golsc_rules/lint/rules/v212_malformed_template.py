"""V212: an English template is not well formed.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedTemplate(LintRule):
    """A predicate's English template (`reads`) is not well formed.

    ## What it catches
    - a word that is not a lower-case word (letters, digits, `-`, `'`): `"{1} is Honking"`,
      `"{1} is near {2}."`;
    - a word reserved by the English rule syntax: `if`, `then`, `unless`, `must`, `may`,
      `should`;
    - argument slots that are not `{1}` to `{n}`, each exactly once, for a predicate with n
      arguments;
    - an action template that does not start with `{1}` (the modal word goes right after it);
    - a template with no words.

    ## Why it matters
    The structured-English grammar is generated from the templates: they must be plain words
    around the argument slots, with room for the modal word in actions, for rules and facts to
    be parsed and printed.

    ## Example
    ```
    observable Near(road_user, road_user)
      reads "{1} is near"
      means "the two road users are close to each other"
    ```
    and
    ```
    action Signal(vehicle)
      reads "signal {1}"
      means "use the turn signal"
    ```

    ## Fix
    Use lower-case words and every slot once: `reads "{1} is near {2}"`; start an action with
    `{1}`: `reads "{1} signal"` (read as `x must signal`).
    """

    code = "V212"
    name = "malformed-template"
