"""E153: a round has no views.

Emitted by `ir/rounds.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class RoundWithoutViews(LintRule):
    """A round has no views.

    ## What it catches
    A round whose `"views"` object is empty.

    ## Why it matters
    A round is one scene as several vehicles see it; with no vehicle there is no uplink, no
    downlink and nothing to measure. A scene seen from one place is a scene file
    (`golsc-rules closure --facts`).

    ## Example
    ```
    {"entities": {"v1": "vehicle"}, "views": {}}
    ```

    ## Fix
    Give at least one vehicle's view (it may be empty):
    ```
    {"entities": {"v1": "vehicle"}, "views": {"v1": []}}
    ```
    """

    code = "E153"
    name = "round-without-views"
