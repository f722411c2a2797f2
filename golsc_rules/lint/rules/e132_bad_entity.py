"""E132: an entity has a bad name or is declared twice.

Emitted by `ir/cases.py`, `ir/scene.py`; this class documents the code and makes it selectable
(no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class BadEntity(LintRule):
    """An entity of a scene or test case has a bad name, or is declared twice.

    ## What it catches
    - in a scene, an entity name that is not a lower-case identifier (a letter or `_`, then
      letters, digits and `_`): `V1`, `car-1`;
    - in a test case (`*.tests`), an entity listed twice under `entities`.

    (A JSON object with a repeated key keeps its last value without notice; that is not
    reported.)

    ## Why it matters
    Entity names are the arguments of facts and goals, which are read as lower-case names; an
    entity declared twice may be given two sorts.

    ## Example
    ```
    {"entities": {"V1": "vehicle"}, "facts": []}
    ```
    and
    ```
    test TS-001-pos "Stop for a steady red light"
      entities v1: vehicle, v1: pedestrian
      facts FacesRed(v1)
      expect must Stop(v1) by TS-001
    ```

    ## Fix
    Name entities like `v1`, `p1`, `bus_2`, and declare each once.
    """

    code = "E132"
    name = "bad-entity"
