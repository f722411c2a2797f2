"""E170: a run record that `golsc-rules report` cannot use (the JSON `replay --out` writes).

Emitted by `report.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class BadRunRecord(LintRule):
    """A run record is valid JSON of the wrong shape, or repeats another run.

    ## What it catches
    In the folder given to `golsc-rules report` (its `records/*.json`): a record that is not
    an object; a missing field (`scenario`, `strategy`, `budget`, `seed`, `collisions`,
    `vehicles`, and per vehicle `rc`, `ip`, `ds`, `ul_sr`, `dl_sr`, `bits`; per collision
    `vehicle`, `partner`, `partner_type`, `time`); a value of the wrong type or out of range
    (an SR or a DS outside [0, 1], a negative seed); a malformed `failures` list; or two
    records of the same scenario, strategy, budget and seed. The location is the field's key,
    else the start of the file. Invalid JSON is E130. The command stops with exit 2.

    ## Why it matters
    A record read with a field missing or out of range would put a wrong number into the
    results table, silently; a run recorded twice would count twice in the mean.

    ## Example
    ```
    {"scenario": "junction_a", "strategy": "full", "budget": 25, "seed": 0,
     "collisions": [], "vehicles": {"v1": {"rc": 1.0, "ip": 1.0, "ds": 1.4,
     "ul_sr": 1.0, "dl_sr": 1.0, "bits": 120}}}
    ```

    ## Fix
    Write records with `golsc-rules replay ... --out DIR` rather than by hand, or correct the
    field (`"ds": 1.0`: DS = RC x IP is at most 1).
    """

    code = "E170"
    name = "bad-run-record"
