"""Components of one's own (docs/extending.md): a module that a YAML names by import path,
imported and checked against its family's contract, and the key that names its compiled code.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import inspect
import re
from types import ModuleType


def load(name: str, needs: tuple[str, ...], contract: str) -> ModuleType:
    """Module ``name`` with the attributes ``needs`` (``contract``: where they are written
    down); ValueError names what is wrong."""
    try:
        module = importlib.import_module(name)
    except Exception as exc:  # noqa: BLE001 - the user's module: any error is a bad input
        raise ValueError(f"cannot import {name!r} ({type(exc).__name__}: {exc}); is its folder "
                         "given with user=DIR?") from None  # fmt: skip
    missing = [a for a in needs if not hasattr(module, a)]
    if missing:
        raise ValueError(f"module {name!r} lacks {', '.join(missing)} (see {contract})")
    return module


@functools.cache
def source_key(module: ModuleType) -> str:
    """The module's name and the sha256 of its source file (12 digits), as an identifier: a
    loop compiled with the module's functions is cached under it (numba does not notice when
    a function in another file changes), and a run records it. Read once per process, the
    first time it is asked for (soon after the import): a file edited later in a long process
    (a sweep, a tuning study) does not give the code this process imported the new file's key,
    under which a later process would load that older code."""
    with open(inspect.getsourcefile(module), "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()[:12]
    return f"{re.sub(r'[^0-9A-Za-z]', '_', module.__name__)}_{digest}"
