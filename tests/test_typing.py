"""mypy type-checks the package (style: small typed functions, py.typed)."""

from __future__ import annotations

import subprocess
import sys

from conftest import REPO


def test_the_package_type_checks():
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental"], cwd=REPO,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("Success"), r.stdout
