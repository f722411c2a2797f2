"""E120: a fact or goal is not one literal.

Emitted by `ir/facts.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class MalformedFact(LintRule):
    """A fact or goal is not one plain literal.

    ## What it catches
    In facts and goals (`golsc-rules facts`, the `scene "..."` sentences of a test case), in
    English or FOL:

    - an English fact sentence whose `it is not the case that` covers more than one literal,
      such as a sort phrase that introduces its subject (`... that a pedestrian p1 is in the
      path of v1`) or a modal literal;
    - a negated modal goal, such as `~MustYield(v1, p1)`.

    ## Why it matters
    A fact is one ground literal that perception reports, possibly negated; a goal asks whether
    one conclusion is derived. "It is not the case that a pedestrian p1 is in the path of v1"
    could deny either part, and the negation of a goal is not a goal (that a conclusion is not
    derived is a different question from whether its negation holds).

    ## Example
    A facts file for `golsc-rules facts --syntax fol`:
    ```
    Pedestrian(p1), ~MustYield(v1, p1)
    ```
    or, in English:
    ```
    p1 is a pedestrian. it is not the case that a pedestrian p1 is in the path of v1.
    ```

    ## Fix
    One literal a sentence: `p1 is a pedestrian. it is not the case that p1 is in the path of
    v1.`; ask for the goal itself, `MustYield(v1, p1)`.
    """

    code = "E120"
    name = "malformed-fact"
