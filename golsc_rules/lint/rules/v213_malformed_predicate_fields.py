"""V213: a predicate's reads, means or threshold is missing, repeated or misplaced.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedPredicateFields(LintRule):
    """A predicate's `reads`, `means` or `threshold` field is missing, repeated or misplaced.

    ## What it catches
    - an `observable` or `action` without `reads` or without `means`;
    - a field given twice;
    - a `threshold` on an action (only observables have one).

    ## Why it matters
    `reads` makes the predicate usable in English, `means` is what reviewers and perception
    engineers check a rule against, and `threshold` is the numeric definition perception
    implements; actions are concluded by rules, not measured.

    ## Example
    ```
    observable Honking(vehicle)
      reads "{1} is honking"
    ```
    and
    ```
    action Honk(vehicle)
      reads "{1} honk"
      means "sound the horn"
      threshold "at least 0.5 s"
    ```

    ## Fix
    Give every predicate one `reads` and one `means`; move an action's number into the
    meaning of the rule or of an observable.
    """

    code = "V213"
    name = "malformed-predicate-fields"
