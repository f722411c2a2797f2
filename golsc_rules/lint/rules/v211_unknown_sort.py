"""V211: a sort is not declared.

Emitted by `ir/vocabulary.py`; this class documents the code and makes it selectable (no
`check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class UnknownSort(LintRule):
    """A sort is used but not declared.

    ## What it catches
    A sort name that no `sort` declaration introduces: a parent after `<`, an argument sort of
    an `observable` or `action`, or a member of a `disjoint` list. The help line suggests the
    closest declared sort.

    ## Why it matters
    Sorts are how rules are checked for variables that can stand for nothing (V203), and how
    facts are checked; an undeclared sort makes that impossible, and a predicate declared with
    one is not loaded.

    ## Example
    ```
    observable OnBike(bicycle)
      reads "{1} is on a bike"
      means "the road user rides a bicycle"
    ```
    (the vocabulary's sort is `cyclist`).

    ## Fix
    Correct the name, or declare the sort: `sort bicycle < road_user "bicycle"`.
    """

    code = "V211"
    name = "unknown-sort"
