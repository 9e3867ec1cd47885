"""ailc: adaptive iterative learning control of nonlinear time-delay systems.

Importing the package points numba's on-disk cache at a folder keyed by a hash of the
package's compiled modules' sources (:func:`compiled_modules`; inside ``NUMBA_CACHE_DIR`` when
the environment sets it): numba does not notice when a function that a cached function calls
changes in another file, so a cache per source version is the only safe one.
Inside it the package's functions are found by their place in the package
(:mod:`ailc_cli.engine.jitcache`), so every checkout of the same sources shares them.
"""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"

PACKAGE_DIR = Path(__file__).resolve().parent


# The layers whose functions the loops compile, whether or not a module imports numba itself:
# a scheme's rhs, a plant's accel, a clock are plain functions that the engine compiles and
# inlines into a loop cached under engine/loop.py.
COMPILED_LAYERS = ("engine", "components", "schemes")


def compiled_modules(package: Path = PACKAGE_DIR) -> list[Path]:
    """The package's compiled modules, in a fixed order: every module of
    :data:`COMPILED_LAYERS` and any other that imports numba (records/metrics.py)."""
    found = []
    for path in sorted(package.rglob("*.py")):
        layer = path.relative_to(package).parts[0]
        if layer in COMPILED_LAYERS or b"from numba import" in path.read_bytes():
            found.append(path)
    return found


def _source_hash(package: Path = PACKAGE_DIR) -> str:
    """sha256 (16 digits) of the package's compiled modules (:func:`compiled_modules`), what
    the cache holds."""
    digest = hashlib.sha256()
    for path in compiled_modules(package):
        digest.update(path.relative_to(package).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


def _keyed_cache(environ: dict) -> str:
    """The numba cache folder of this version of the sources: ``ailc-<hash>`` inside the
    user's ``NUMBA_CACHE_DIR`` (as cluster sites set it) or inside ``~/.cache/ailc/numba``.
    Idempotent: a worker that inherits the keyed folder keeps it."""
    leaf = f"ailc-{_source_hash()}"
    given = environ.get("NUMBA_CACHE_DIR")
    if given and Path(given).name == leaf:
        return given
    if given:
        return str(Path(given) / leaf)
    root = Path(environ.get("XDG_CACHE_HOME", Path.home() / ".cache"))
    return str(root / "ailc" / "numba" / leaf)


os.environ["NUMBA_CACHE_DIR"] = _keyed_cache(os.environ)
# The package's own functions are cached by their file's place in the package, not its
# absolute path (ailc_cli/engine/jitcache.py); any other file as numba caches it.
os.environ.setdefault("NUMBA_CACHE_LOCATOR_CLASSES", ",".join([
    "ailc_cli.engine.jitcache.PackageCacheLocator", "UserProvidedCacheLocator",
    "InTreeCacheLocator",    "UserWideCacheLocator", "IPythonCacheLocator", "ZipCacheLocator",
]))  # fmt: skip
if "numba.core.config" in sys.modules:  # numba read its settings when imported before ailc:
    # without these it would cache the package's loops beside its files, keyed per file alone
    # (the two alone: reloading every setting would drop those a script made in code)
    _config = sys.modules["numba.core.config"]
    _config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
    _config.CACHE_LOCATOR_CLASSES = os.environ["NUMBA_CACHE_LOCATOR_CLASSES"]


def __getattr__(name: str):
    """``ailc_cli.load_run`` and ``ailc_cli.load_sweep`` (:mod:`ailc_cli.records.analysis`),
    imported
    on first use: pandas is not imported by ``import ailc_cli``."""
    if name in ("load_run", "load_sweep"):
        from ailc_cli.records import analysis

        return getattr(analysis, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
