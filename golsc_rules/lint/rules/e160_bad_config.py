"""E160: a mistake in the project configuration (golsc-rules.toml or [tool.golsc-rules]).

Emitted by `config.py`; this class documents the code and makes it selectable (no `check`).
"""

from __future__ import annotations

from golsc_rules.lint.base import LintRule


class BadConfig(LintRule):
    """The project configuration has a mistake: bad TOML, an unknown key or a wrong value.

    ## What it catches
    In a `golsc-rules.toml`, or the `[tool.golsc-rules]` table of a `pyproject.toml` (the
    first found from the working folder up): a TOML syntax error, a key that is not a setting
    (with a did-you-mean), a value of the wrong type (`bound = "4"`), a path that does not
    exist (paths are read against the config file's folder), or an unknown lint code in
    `select`, `ignore` or `per-file-ignores`. Every command that reads the configuration
    stops with exit 2, located at the key.

    ## Why it matters
    A setting that is silently dropped leaves the command checking another corpus, or with
    another budget, than the one the author wrote down.

    ## Example
    ```
    [tool.golsc-rules]
    bonud = 6
    ```

    ## Fix
    Spell the key as `docs/cli.md` lists it:
    ```
    [tool.golsc-rules]
    bound = 6
    ```
    """

    code = "E160"
    name = "bad-config"
