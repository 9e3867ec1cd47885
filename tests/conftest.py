"""Shared fixtures: the `ailc` command run in a process of its own inside a temporary folder."""

from __future__ import annotations

import atexit
import contextlib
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


class NotStarted(Exception):
    """The zygote could not start a command (it is stopped; a fresh process runs the command)."""


class _Zygote:
    """tests/zygote.py, started with this process's environment on first use."""

    def __init__(self) -> None:
        self.base = dict(os.environ)
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).with_name("zygote.py")),
                                      str(AILC)], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     env=self.base, bufsize=0)  # fmt: skip
        self.loaded = json.loads(self._line(120))  # its environment once its modules loaded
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
        """The command's CompletedProcess; NotStarted if the zygote could not start it."""
        with tempfile.TemporaryDirectory() as tmp:
            out, err = Path(tmp, "out"), Path(tmp, "err")
            request = json.dumps([list(args), str(cwd), environ, str(out), str(err)]) + "\n"
            try:
                data = request.encode()
                while data:
                    data = data[os.write(self.proc.stdin.fileno(), data) :]
                pid = json.loads(self._line(timeout))
            except (OSError, ValueError):  # a zygote that died: the command did not start
                self.end()
                raise NotStarted from None
            try:
                if not select.select([self.proc.stdout], [], [], timeout)[0]:
                    with contextlib.suppress(ProcessLookupError):  # it may have just ended
                        os.kill(pid, signal.SIGKILL)
                    self._line(timeout)  # its status: the zygote reaped it
                    raise subprocess.TimeoutExpired([str(AILC), *args], timeout)
                code = os.waitstatus_to_exitcode(json.loads(self._line(timeout)))
            except (OSError, ValueError) as exc:  # the command ran: it is not run again
                self.end()
                raise RuntimeError(f"the zygote failed while `ailc {' '.join(args)}` ran") from exc
            encoding = locale.getpreferredencoding(False)  # as subprocess.run(text=True)
            return subprocess.CompletedProcess(
                [str(AILC), *args], code, out.read_text(encoding), err.read_text(encoding)
            )

    def _line(self, timeout: float) -> bytes:
        """One answer line, read a byte at a time from the unbuffered pipe (``bufsize=0``): no
        answer waits in a buffer where select would not see it."""
        line = b""
        while not line.endswith(b"\n"):
            if not select.select([self.proc.stdout], [], [], timeout)[0]:
                raise OSError("the zygote did not answer")
            byte = self.proc.stdout.read(1)
            if not byte:
                raise OSError("the zygote ended")
            line += byte
        return line

    def end(self) -> None:
        """Stop the zygote; the next command starts another."""
        global _zygote
        self.proc.kill()
        self.proc.wait()
        _zygote = None


_zygote: _Zygote | None = None


def run_ailc(args: list[str], cwd: Path, env: dict | None = None, timeout: float = 300
             ) -> subprocess.CompletedProcess:  # fmt: skip
    """``ailc ARGS`` in ``cwd``, in a process of its own, with this process's environment plus
    ``env``: what ``subprocess.run([AILC, *args], capture_output=True, text=True)`` returns.
    Forked from a zygote (tests/zygote.py) where the environment allows; a fresh process where
    it does not, or where the zygote failed (it is started again for the next command)."""
    global _zygote
    env = {**os.environ, **(env or {})}
    if _zygote is None:
        _zygote = _Zygote()
    environ = _zygote.takes(env)
    if environ is not None:
        with contextlib.suppress(NotStarted):
            return _zygote.run(args, cwd, environ, timeout)
    return subprocess.run([str(AILC), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=env)  # fmt: skip


@pytest.fixture
def ailc(tmp_path):
    """Run ``ailc ARGS`` in ``tmp_path`` (``env``: extra variables); returns the
    CompletedProcess."""

    def run(*args: str, timeout: float = 300, env: dict | None = None
            ) -> subprocess.CompletedProcess:  # fmt: skip
        return run_ailc(list(args), tmp_path, {"COLUMNS": "200", **(env or {})}, timeout)

    run.cwd = tmp_path
    return run


def run_folders(root: Path) -> list[Path]:
    return sorted((root / "outputs" / "runs").iterdir())
