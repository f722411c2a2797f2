"""The layer rules of docs (style): z3 only in the logic layer, highway-env and gymnasium only in
the simulator layer, and nothing but the CLI prints. Read from the package's real imports."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "golsc_rules"

ONLY_IN = {"z3": ("logic",), "highway_env": ("sim",), "gymnasium": ("sim",),
           "pygame": ("sim",)}


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            out.add(node.module.split(".")[0])
    return out


def _layer(path: Path) -> str:
    return path.relative_to(PACKAGE).parts[0]


def test_heavy_back_ends_are_imported_only_in_their_layer() -> None:
    wrong = [f"{p.relative_to(PACKAGE)} imports {m}"
             for p in sorted(PACKAGE.rglob("*.py")) for m in _imports(p)
             if m in ONLY_IN and _layer(p) not in ONLY_IN[m]]
    assert not wrong, wrong


def test_the_simulator_layer_is_used_only_by_the_cli() -> None:
    users = [str(p.relative_to(PACKAGE)) for p in sorted(PACKAGE.rglob("*.py"))
             if _layer(p) not in ("sim", "cli")
             and "sim" in {n.module.split(".")[1] for n in ast.walk(ast.parse(p.read_text()))
                           if isinstance(n, ast.ImportFrom) and n.module
                           and n.module.startswith("golsc_rules.")
                           and len(n.module.split(".")) > 1}]
    assert not users, users


#: modules run as programs of their own (`python -m ...`), with the reason
SCRIPTS = {"reference.py": "regenerates the vocabulary reference pages of docs/"}


def test_only_the_cli_prints() -> None:
    printing = []
    for p in sorted(PACKAGE.rglob("*.py")):
        if _layer(p) == "cli" or str(p.relative_to(PACKAGE)) in SCRIPTS:
            continue
        for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id == "print"):
                printing.append(f"{p.relative_to(PACKAGE)}:{node.lineno}")
    assert not printing, printing
