"""mypy type-checks the package (style: small typed functions, py.typed)."""

from __future__ import annotations

import subprocess
import sys

import pytest

from conftest import REPO


@pytest.mark.slow  # 14 s: .ci/run type-checks the package on its own line, outside the test run
def test_the_package_type_checks():
    r = subprocess.run([sys.executable, "-m", "mypy", "--no-incremental"], cwd=REPO,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith("Success"), r.stdout
