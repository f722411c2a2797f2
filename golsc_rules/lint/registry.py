"""Every lint rule, by code; selection by code or code prefix."""

from __future__ import annotations

import importlib
import pkgutil

from golsc_rules.lint import rules as _rules_pkg
from golsc_rules.lint.base import LintRule


def all_rules() -> dict[str, type[LintRule]]:
    """Code -> rule class, sorted by code; one module per rule under lint/rules/."""
    found: dict[str, type[LintRule]] = {}
    for info in sorted(pkgutil.iter_modules(_rules_pkg.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{_rules_pkg.__name__}.{info.name}")
        for value in vars(module).values():
            if isinstance(value, type) and issubclass(value, LintRule) and value is not LintRule \
                    and value.__module__ == module.__name__:
                found[value.code] = value
    return dict(sorted(found.items()))


# A file that could not be read or parsed: never hidden by --select, --ignore, per-file
# ignores or `# noqa` (as ruff reports invalid syntax under any selection).
ALWAYS_REPORTED = frozenset({"E100", "E101", "E102", "E104", "E105", "E106", "E110"})


def selected(code: str, select: list[str], ignore: list[str]) -> bool:
    """A code is reported when a select prefix matches (or none is given) and no ignore does;
    the codes of ALWAYS_REPORTED always are."""
    if code in ALWAYS_REPORTED:
        return True
    if select and not any(code.startswith(s) for s in select):
        return False
    return not any(code.startswith(i) for i in ignore)


def unknown_selectors(selectors: list[str]) -> list[str]:
    codes = list(all_rules())
    return [s for s in selectors if not any(c.startswith(s) for c in codes)]
