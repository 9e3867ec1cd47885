"""Fault injection for the tests, loaded at start-up by a subprocess that has this folder on
PYTHONPATH. ``AILC_FAULT`` is a comma-separated list of faults:

- ``errno:FUNC:CODE[:PATH]``: ``os.FUNC`` (mkdir, open, replace) raises OSError(CODE) when
  called on a path under PATH (any path if PATH is empty)
- ``disk:N:FREE``: ``shutil.disk_usage`` reports FREE bytes free from its N-th call on (1-based)
- ``h5:N:CODE``: the N-th h5py ``create_dataset`` raises OSError(CODE), as HDF5 does on a full disk
- ``crash:KEY:VALUE``: building the closed loop raises RuntimeError when config KEY == VALUE
"""

import os

_faults = [f.split(":") for f in os.environ.get("AILC_FAULT", "").split(",") if f]


def _errno_fault(func: str, code: str, under: str = "") -> None:
    real = getattr(os, func)

    def faulty(path, *args, **kwargs):
        if os.fspath(path).startswith(under) if isinstance(path, str | bytes | os.PathLike) else 0:
            raise OSError(int(code), os.strerror(int(code)), os.fspath(path))
        return real(path, *args, **kwargs)

    setattr(os, func, faulty)


def _disk_fault(after: str, free: str) -> None:
    import shutil

    real, calls = shutil.disk_usage, [0]

    def faulty(path):
        calls[0] += 1
        usage = real(path)
        return usage._replace(free=int(free)) if calls[0] >= int(after) else usage

    shutil.disk_usage = faulty


def _h5_fault(after: str, code: str) -> None:
    import h5py

    real, calls = h5py.Group.create_dataset, [0]

    def faulty(self, *args, **kwargs):
        calls[0] += 1
        if calls[0] >= int(after):
            raise OSError(int(code), "Can't write data (file write failed: errno = 28)")
        return real(self, *args, **kwargs)

    h5py.Group.create_dataset = faulty


def _crash_fault(key: str, value: str) -> None:
    import ailc_cli.running.app as app

    real = app.build_loop

    def faulty(cfg):
        if str(cfg.get(key)) == value:
            raise RuntimeError(f"injected crash for {key}={value}")
        return real(cfg)

    app.build_loop = faulty


_KINDS = {"errno": _errno_fault, "disk": _disk_fault, "h5": _h5_fault, "crash": _crash_fault}
for kind, *args in _faults:
    _KINDS[kind](*args)
