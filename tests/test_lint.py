"""Workspace hygiene: catkin_lint is clean on every package."""
import shutil
import subprocess
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "catkin_ws" / "src"


@pytest.mark.skipif(shutil.which("catkin_lint") is None, reason="catkin_lint is not installed")
def test_catkin_lint_is_clean():
    completed = subprocess.run(["catkin_lint", "-W2", "--strict", str(SRC)],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    assert completed.returncode == 0, completed.stdout
