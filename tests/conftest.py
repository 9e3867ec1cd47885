"""Shared fixtures: the `ailc` command run in a subprocess inside a temporary folder."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

AILC = Path(sys.executable).with_name("ailc")


@pytest.fixture
def ailc(tmp_path):
    """Run ``ailc ARGS`` in ``tmp_path`` (``env``: extra variables); returns the
    CompletedProcess."""

    def run(*args: str, timeout: float = 300, env: dict | None = None
            ) -> subprocess.CompletedProcess:  # fmt: skip
        env = {**os.environ, "COLUMNS": "200", **(env or {})}  # env may set COLUMNS
        return subprocess.run([str(AILC), *args], cwd=tmp_path, capture_output=True, text=True,
                              timeout=timeout, env=env)  # fmt: skip

    run.cwd = tmp_path
    return run


def run_folders(root: Path) -> list[Path]:
    return sorted((root / "outputs" / "runs").iterdir())
