"""Z505: The English and FOL forms of a rule are not equivalent (a `lint --deep` rule: runs the Z3 checks of `golsc-rules prove`)."""

from __future__ import annotations

from golsc_rules.errors import Severity
from golsc_rules.lint.base import DeepLintRule


class EnglishFolNotEquivalent(DeepLintRule):
    """The English and FOL forms of a rule are not equivalent.

    ## What it catches
    A rule written in both forms whose English and FOL forms, lowered to clauses, fire on different scenes or conclude different things (decided by Z3 over an unbounded domain). Forms whose IRs are identical are equivalent without asking the solver; R406 reports any syntactic difference, this rule says whether the difference changes the meaning.

    ## Why it matters
    Readers trust the English and machines read the FOL: when they differ, the rule does not say what its author believes.

    ## Example
    ```
    rule TT-001 "Yield to a pedestrian in the path"
      handbook "Pedestrians and crosswalks > Crosswalks"
      fol forall x, y. Vehicle(x) & InPathOf(y, x) -> must Yield(x, y)
      english "If x is a vehicle and y can see x, then x must yield to y."
    ```

    ## Fix
    Make both forms state the same conditions; `golsc-rules show RULE --as english` renders the FOL form.
    """

    code = "Z505"
    name = "english-fol-not-equivalent"
    severity = Severity.ERROR
