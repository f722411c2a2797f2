"""V210: a sort or predicate is declared twice.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class DuplicateDeclaration(LintRule):
    """A sort or predicate is declared twice.

    ## What it catches
    A `sort`, `observable` or `action` whose name an earlier declaration already uses, in the
    same or another `.vocab` file of the vocabulary. That includes a predicate named like the
    sort predicate that a sort declares (`Vehicle` for `sort vehicle`). The help line gives the
    first declaration; the second is ignored.

    ## Why it matters
    A name must mean one thing: rules, facts and the English grammar look predicates up by
    name, and two declarations may give different sorts, readings or meanings.

    ## Example
    ```
    observable Stopped(vehicle)
      reads "{1} has stopped"
      means "the vehicle is at a complete stop"
    ```
    in a vocabulary that already declares `observable Stopped(road_user)`.

    ## Fix
    Remove one declaration, or give the new predicate its own name.
    """

    code = "V210"
    name = "duplicate-declaration"
