"""A process that loads ailc once and forks a child for each command a test runs.

Each child is a process of its own that runs ``ailc ARGS`` as the entry script does (its
``sys.path[0]``, ``sys.argv``, working folder, environment, fds 0-2 and exit through
``SystemExit``), without paying again what every ``ailc`` process pays before its command
starts: the interpreter, the modules of numpy, numba, scipy and Hydra, and numba's registries
(about 1.3 s of a 1.5 s refusal). :func:`tests.conftest.run_ailc` uses it where the command's
environment is the one the zygote started with; any other environment gets a fresh process.

The zygote itself never runs a command and compiles nothing (its only threads are OpenBLAS's
pools, which, as for ailc's own forked workers, OpenBLAS's fork handlers take care of), so a
child forks from a state every ``ailc`` process passes through. The children share the
zygote's string-hash seed (a fresh process draws its own): two commands compared with each
other do not vary it. Protocol (lines of JSON): the first
answer is the zygote's environment once the modules are loaded; each request is ``[args, cwd,
environ, out, err]`` (``environ``: the variables to set), answered by the child's pid and then
its wait status.
"""

from __future__ import annotations

import json
import os
import sys

ENTRY = sys.argv[1]  # the `ailc` script
sys.path[0] = os.path.dirname(ENTRY)  # as when the script runs: its folder, not tests/
sys.argv = [ENTRY]

import ailc_cli.__main__  # noqa: E402
import ailc_cli.cli.commands  # noqa: E402, F401  (what ailc_cli.__main__.main imports)


def _load_numba() -> None:
    """numba's registries, which its first compiled call loads (after ailc_cli has pointed
    numba's cache at its folder)."""
    from numba.core.registry import cpu_target

    cpu_target.typing_context.refresh()
    cpu_target.target_context.refresh()


def _answer(value) -> None:
    os.write(1, (json.dumps(value) + "\n").encode())


def _child(args: list[str], cwd: str, environ: dict[str, str], out: str, err: str) -> None:
    os.chdir(cwd)
    os.environ.update(environ)
    for fd, path, flags in ((0, os.devnull, os.O_RDONLY),
                            (1, out, os.O_WRONLY | os.O_CREAT | os.O_TRUNC),
                            (2, err, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)):  # fmt: skip
        opened = os.open(path, flags, 0o644)
        os.dup2(opened, fd)
        os.close(opened)
    sys.argv = [ENTRY, *args]
    ailc_cli.__main__.main()  # exits through SystemExit, as the entry script
    sys.exit(0)


_load_numba()
_answer(dict(os.environ))
for line in sys.stdin.buffer:
    request = json.loads(line)
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        _child(*request)
    _answer(pid)
    _answer(os.waitpid(pid, 0)[1])
