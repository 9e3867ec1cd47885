"""Where numba caches the package's compiled functions: a folder per source file *inside the
package* (``ailc_cli``, ``ailc_cli/schemes``), not per absolute path as numba's own locator
does, so that every checkout or install of the same sources (a fresh clone, a cluster's venv)
reads the loops that another compiled. ``ailc_cli/__init__.py`` selects it through numba's
``NUMBA_CACHE_LOCATOR_CLASSES`` and keys the cache folder by the sources of the package's
compiled modules; numba checks each function's source file by its content as well.
"""

from __future__ import annotations

from pathlib import Path

from numba.core import config
from numba.core.caching import UserProvidedCacheLocator

PACKAGE_DIR = Path(__file__).resolve().parents[1]  # ailc_cli/ (not imported: the engine
# imports nothing above it, and the package's __init__ reaches every layer)


class PackageCacheLocator(UserProvidedCacheLocator):
    """numba's locator for ``NUMBA_CACHE_DIR``, for the package's own files only, with the
    file's folder relative to the package's parent as the subfolder."""

    @classmethod
    def from_function(cls, py_func, py_file):
        if not config.CACHE_DIR or not Path(py_file).resolve().is_relative_to(PACKAGE_DIR):
            return None
        return super().from_function(py_func, py_file)

    @classmethod
    def get_suitable_cache_subpath(cls, py_file):
        return "_".join(Path(py_file).resolve().parent.relative_to(PACKAGE_DIR.parent).parts)
