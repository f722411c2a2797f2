"""V218: the vocabulary's English templates are ambiguous.

Emitted by `syntax/english.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class AmbiguousTemplates(LintRule):
    """The vocabulary's English templates are ambiguous, so no English grammar can be built.

    ## What it catches
    A conflict in the structured-English grammar generated from the templates: two templates
    that read the same (including a template that reads like a sort phrase, `"{1} is a
    vehicle"`), or a template that is another one followed by `and` or `or` and more words, so
    that a sentence could be split in two ways. The message quotes the parser generator's
    conflict; the diagnostic has no location.

    ## Why it matters
    While it is reported, no English sentence is read: English forms are skipped, rules
    written only in English are not loaded, and English facts cannot be parsed.

    ## Example
    ```
    observable Halted(road_user)
      reads "{1} is stopped"
      means "the road user is not moving"
    ```
    in a vocabulary that already has `Stopped` reading `"{1} is stopped"`.

    ## Fix
    Give each predicate its own words; if two predicates mean the same, keep one. Avoid a
    template that is another template plus `and ...` or `or ...`.
    """

    code = "V218"
    name = "ambiguous-templates"
