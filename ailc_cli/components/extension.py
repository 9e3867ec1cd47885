"""Component modules (docs/extending.md): a module that a YAML names by import path, imported,
and the key that names the code compiled with it."""

from __future__ import annotations

import contextlib
import functools
import hashlib
import importlib
import importlib.util
import inspect
import os
import re
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import TypeVar

import numpy as np

T = TypeVar("T")


def load(name: str) -> ModuleType:
    """Module ``name``, imported; ValueError says why it cannot be (its form and functions are
    checked by :meth:`ailc_cli.components.form.Form.check`)."""
    from ailc_cli.interrupt import is_signal

    try:
        if is_own(name) and name not in sys.modules:
            with _own_cache(name):
                return importlib.import_module(name)
        return importlib.import_module(name)
    except KeyboardInterrupt as exc:
        if is_signal(exc):  # Ctrl-C or SIGTERM while it imports: the run is interrupted
            raise
        raise ValueError(f"cannot import {name!r} (it raised KeyboardInterrupt at its "
                         "import)") from None  # fmt: skip
    except SystemExit as exc:  # sys.exit() at its import: not ailc's exit code
        raise ValueError(f"cannot import {name!r} (it calls sys.exit({exc.code!r}) at its "
                         "import)") from None  # fmt: skip
    except Exception as exc:  # noqa: BLE001 - the user's module: any error is a bad input
        raise ValueError(f"cannot import {name!r} ({type(exc).__name__}: {exc}); is its folder "
                         "given with user=DIR?") from None  # fmt: skip


def guarded(key: str, module: ModuleType, what: str, call: Callable[[], T],
            passes: tuple[type[BaseException], ...] = ()) -> T:  # fmt: skip
    """``call()``, code of a component module: a ConfigError passes; one of ``passes`` (an
    error whose message says it all, e.g. :func:`made`'s) is a ConfigError of ``key`` and that
    message; anything else it raises (an exception, ``sys.exit()``, a KeyboardInterrupt that no
    signal sent) is a ConfigError of one line naming ``key`` (``plant.module=NAME``), ``what``
    failed, why, and the module's file."""
    from ailc_cli.errors import ConfigError
    from ailc_cli.interrupt import is_signal

    try:
        return call()
    except ConfigError:
        raise
    except passes as exc:
        raise ConfigError(f"{key}: {exc}") from None
    except KeyboardInterrupt as exc:
        if is_signal(exc):
            raise
        why = "it raised KeyboardInterrupt"
    except SystemExit as exc:
        why = f"it calls sys.exit({exc.code!r})"
    except Exception as exc:  # noqa: BLE001 - the component's own code: any error is a bad input
        why = f"{type(exc).__name__}: {(str(exc).splitlines() or [''])[0]}"
    where = inspect.getsourcefile(module) or module.__name__
    raise ConfigError(f"{key}: {what} failed ({why}), in {where}") from None


def module_rules(module: ModuleType) -> dict:
    """The module's ``RULES`` (none: {}), each key a string and each rule a function of the
    key's value (ValueError otherwise)."""
    rules = getattr(module, "RULES", {})
    if not (isinstance(rules, dict) and all(isinstance(k, str) and callable(r)
                                            for k, r in rules.items())):  # fmt: skip
        raise ValueError(
            "RULES must map each of its keys to a rule, a function of the key's "
            "value (see ailc_cli.ranges)"
        )
    return rules


def apply_rules(cfg, module: ModuleType, group: str) -> None:
    """The ranges a component module declares for its keys (its ``RULES``, ``group.<key>``),
    applied to ``cfg``; a malformed table or a rule that raises is refused naming the module."""
    from ailc_cli.ranges import apply

    key = f"{group}.module={module.__name__}"
    rules = guarded(key, module, "its RULES", lambda: module_rules(module))
    guarded(key, module, "a rule of its RULES",
            lambda: apply(cfg, {f"{group}.{k}": rule for k, rule in rules.items()}))  # fmt: skip


def run_hook(cfg, defaults, module: ModuleType, group: str) -> None:
    """The module's own ``check(cfg, defaults)``, if it has one; what it raises other than a
    ConfigError is refused naming the module."""
    hook = getattr(module, "check", None)
    if hook is not None:
        guarded(f"{group}.module={module.__name__}", module, "check(cfg, defaults)",
                lambda: hook(cfg, defaults))  # fmt: skip


@contextlib.contextmanager
def _own_cache(name: str):
    """numba's cache folder, while module ``name`` of one's own (and what it imports) is
    imported, keyed by the ``.py`` files of its folder tree (:func:`_sources`) inside the
    package's keyed folder: numba keys a cached function by its own file alone, so a law whose
    compiled helper lives in another file would load its old code after an edit to the
    helper. numba reads the folder when a function is decorated, that is, at the import."""
    from numba.core import config

    spec = importlib.util.find_spec(name)
    if spec is None or not spec.origin or not config.CACHE_DIR:
        yield
        return
    digest = _files_digest(Path(spec.origin).resolve().parent)
    package_folder = config.CACHE_DIR
    config.CACHE_DIR = os.path.join(package_folder, f"own-{digest.hexdigest()[:16]}")
    try:
        yield
    finally:
        config.CACHE_DIR = package_folder


def is_own(name: str) -> bool:
    """Whether module ``name`` is one of one's own, not one the package ships."""
    return name != "ailc_cli" and not name.startswith("ailc_cli.")


@functools.cache
def source_key(module: ModuleType) -> str:
    """The module's name and a sha256 (12 digits) of what its compiled code is made of, as an
    identifier: a loop compiled with the module's functions is cached under it, and a run
    records it. numba keys a cached function by its own file alone, and freezes the global
    values it reads at compile time; so the hash covers every ``.py`` file in the module's
    folder tree (the helpers it may import: :func:`_sources`) and the global constants
    (numbers, strings, tuples, arrays: a value read from the environment at import) of the
    module and of the modules of that tree its globals lead to (:func:`_reached`). Read once
    per process, the first time it is asked for (soon after the import): a file edited later in
    a long process (a sweep, a tuning study) does not give the code this process imported the
    new file's key, under which a later process would load that older code."""
    root = Path(inspect.getsourcefile(module)).resolve().parent
    digest = _files_digest(root)
    for mod in _reached(module, root):
        for key, value in sorted(vars(mod).items()):
            if key.startswith("__"):  # __file__ and the like: where it is, not what it computes
                continue
            if isinstance(value, (bool, int, float, complex, str, bytes, tuple, np.ndarray)):
                digest.update(f"\0{mod.__name__}.{key}={_constant(value)}".encode())
    return f"{re.sub(r'[^0-9A-Za-z]', '_', module.__name__)}_{digest.hexdigest()[:12]}"


# folders of a user's tree that hold no module of the user's own
SKIPPED = ("site-packages", "__pycache__", "node_modules")


# more .py files than this under a module's folder: not a folder of one's own components
MAX_SOURCES = 2000


def _reached(module: ModuleType, root: Path) -> list[ModuleType]:
    """``module`` and the modules under ``root`` that its globals lead to, by name: a module
    it imports, or the module a function, class or constant it imports was defined in (the
    globals that function reads), and theirs in turn. What a process happens to have imported
    besides does not count, so every process computes the same key."""
    found, todo = {module.__name__: module}, [module]
    while todo:
        for value in vars(todo.pop()).values():
            mod = value if isinstance(value, ModuleType) else sys.modules.get(
                getattr(value, "__module__", None) or "")  # fmt: skip
            path = getattr(mod, "__file__", None)
            if mod is not None and mod.__name__ not in found and path and _within(Path(path), root):
                found[mod.__name__] = mod
                todo.append(mod)
    return [found[name] for name in sorted(found)]


def _within(path: Path, root: Path) -> bool:
    real = path.resolve()
    if path.suffix != ".py" or not real.is_relative_to(root):
        return False
    return not any(p in SKIPPED or p.startswith(".") for p in real.relative_to(root).parts)


def _sources(root: Path) -> list[Path]:
    """Every ``.py`` file under ``root``, hidden folders and installed packages left out."""
    found: list[Path] = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d not in SKIPPED and not d.startswith("."))
        found += [Path(folder) / f for f in sorted(files) if f.endswith(".py")]
        if len(found) > MAX_SOURCES:
            raise ValueError(f"{root} holds over {MAX_SOURCES} .py files: give the components "
                             "of one's own a folder of their own (user=DIR)")  # fmt: skip
    return found


def _files_digest(root: Path):
    """sha256 of every ``.py`` file under ``root`` (:func:`_sources`), by place and content."""
    digest = hashlib.sha256()
    for path in _sources(root):
        digest.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes())
    return digest


def _constant(value) -> str:
    """A global's value as numba would freeze it, as text (an array by its bytes)."""
    if isinstance(value, np.ndarray):
        return f"{value.dtype}{value.shape}{hashlib.sha256(value.tobytes()).hexdigest()}"
    return repr(value)


def made(module: ModuleType, node, *args):
    """``module.make(node, *args)``, a key its YAML does not set named with the file (OmegaConf
    says only "Key 'c' is not in struct")."""
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError

    try:
        return module.make(node, *args)
    except (ConfigAttributeError, ConfigKeyError) as exc:
        key = getattr(exc, "full_key", None) or getattr(exc, "key", "?")
        raise ValueError(f"{inspect.getsourcefile(module)}: make() reads {key}, which the "
                         "component's YAML does not set") from None  # fmt: skip
