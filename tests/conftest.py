"""Shared fixtures: the `ailc` command run in a process of its own inside a temporary folder."""

from __future__ import annotations

import atexit
import json
import locale
import os
import select
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

AILC = Path(sys.executable).with_name("ailc")
# what the command reads while it runs, not when its modules load: a zygote's child may set them
RUNTIME = {"COLUMNS", "LINES", "PYTEST_CURRENT_TEST"}


class _Zygote:
    """tests/zygote.py, started with this process's environment on first use."""

    def __init__(self) -> None:
        self.base = dict(os.environ)
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).with_name("zygote.py")),
                                      str(AILC)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     env=self.base)  # fmt: skip
        self.loaded = json.loads(self.proc.stdout.readline())  # its environment once loaded
        atexit.register(self.proc.stdin.close)  # it ends when its requests do

    def takes(self, env: dict[str, str]) -> dict[str, str] | None:
        """The variables a child sets to run in ``env``, or None if ``env`` differs from the
        zygote's in what the modules read when they load."""
        changed = {k: v for k, v in env.items() if self.base.get(k) != v}
        loading = [k for k, v in changed.items() if k not in RUNTIME and self.loaded.get(k) != v]
        if loading or any(k not in env for k in self.base):
            return None
        return {k: v for k, v in changed.items() if k in RUNTIME}

    def run(self, args: list[str], cwd: Path, environ: dict[str, str], timeout: float
            ) -> subprocess.CompletedProcess:  # fmt: skip
        with tempfile.TemporaryDirectory() as tmp:
            out, err = Path(tmp, "out"), Path(tmp, "err")
            request = [list(args), str(cwd), environ, str(out), str(err)]
            self.proc.stdin.write((json.dumps(request) + "\n").encode())
            self.proc.stdin.flush()
            pid = json.loads(self.proc.stdout.readline())
            if not select.select([self.proc.stdout], [], [], timeout)[0]:
                os.kill(pid, signal.SIGKILL)
                self.proc.stdout.readline()
                raise subprocess.TimeoutExpired([str(AILC), *args], timeout)
            code = os.waitstatus_to_exitcode(json.loads(self.proc.stdout.readline()))
            encoding = locale.getpreferredencoding(False)  # as subprocess.run(text=True)
            return subprocess.CompletedProcess(
                [str(AILC), *args], code, out.read_text(encoding), err.read_text(encoding)
            )


_zygote: _Zygote | None = None


def run_ailc(args: list[str], cwd: Path, env: dict | None = None, timeout: float = 300
             ) -> subprocess.CompletedProcess:  # fmt: skip
    """``ailc ARGS`` in ``cwd``, in a process of its own, with this process's environment plus
    COLUMNS=200 plus ``env``: what ``subprocess.run([AILC, *args], capture_output=True,
    text=True)`` returns. Forked from a zygote (tests/zygote.py) where the environment allows."""
    global _zygote
    env = {**os.environ, "COLUMNS": "200", **(env or {})}
    if _zygote is None:
        _zygote = _Zygote()
    environ = _zygote.takes(env)
    if environ is None:
        return subprocess.run([str(AILC), *args], cwd=cwd, capture_output=True, text=True,
                              timeout=timeout, env=env)  # fmt: skip
    return _zygote.run(args, cwd, environ, timeout)


@pytest.fixture
def ailc(tmp_path):
    """Run ``ailc ARGS`` in ``tmp_path`` (``env``: extra variables); returns the
    CompletedProcess."""

    def run(*args: str, timeout: float = 300, env: dict | None = None
            ) -> subprocess.CompletedProcess:  # fmt: skip
        return run_ailc(list(args), tmp_path, env, timeout)

    run.cwd = tmp_path
    return run


def run_folders(root: Path) -> list[Path]:
    return sorted((root / "outputs" / "runs").iterdir())
