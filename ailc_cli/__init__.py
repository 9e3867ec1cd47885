"""ailc: adaptive iterative learning control of nonlinear time-delay systems.

Importing the package points numba's on-disk cache at a folder keyed by a hash of the
package's compiled modules' sources: numba does not notice when a function that a cached
function calls changes in another file, so a cache per source version is the only safe one.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

__version__ = "0.1.0"

PACKAGE_DIR = Path(__file__).resolve().parent


def _source_hash(package: Path = PACKAGE_DIR) -> str:
    """sha256 (16 digits) of the package's compiled modules (those that import numba)."""
    digest = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        text = path.read_bytes()
        if b"from numba import" in text:  # only the compiled modules matter to the cache
            digest.update(path.name.encode())
            digest.update(text)
    return digest.hexdigest()[:16]


if "NUMBA_CACHE_DIR" not in os.environ:
    _cache_root = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    os.environ["NUMBA_CACHE_DIR"] = str(_cache_root / "ailc" / "numba" / _source_hash())


def __getattr__(name: str):
    """``ailc_cli.load_run`` and ``ailc_cli.load_sweep`` (:mod:`ailc_cli.analysis`), imported
    on first use: pandas is not imported by ``import ailc_cli``."""
    if name in ("load_run", "load_sweep"):
        from ailc_cli import analysis

        return getattr(analysis, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
