"""Chapter 2's building blocks against hand-computed values."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ailc_cli.components.actuators.dead_zone import DeadZone, dead_zone
from ailc_cli.components.boundary_layer import eta, m_of_b, s_error, sat, sgn, tanh2_over_s
from ailc_cli.engine import reference as ref
from ailc_cli.engine.loop import ClosedLoop

DZ = DeadZone(m0=1.0, m_amp=0.2, m_omega=1.0, b_r=0.25, b_l=-0.25)


@pytest.mark.parametrize(
    ("v", "t", "expected"),
    [
        (1.0, 0.0, 0.75),  # m(0) = 1: u = v − b_r
        (-1.0, 0.0, -0.75),
        (0.2, 0.3, 0.0),  # inside the dead band
        (-0.25, 1.0, 0.0),  # at b_l: m (v − b_l) = 0
        (2.0, math.pi / 2, 1.2 * 1.75),  # m(π/2) = 1.2
        (-3.0, 3 * math.pi / 2, 0.8 * -2.75),  # m(3π/2) = 0.8
    ],
)
def test_dead_zone_matches_2_3(v, t, expected):
    assert dead_zone(v, t, DZ) == pytest.approx(expected, rel=1e-14, abs=1e-15)


def test_dead_zone_is_m_v_minus_bounded_d1():
    """(2.4)-(2.5): u = m v − d1(v) with |d1| ≤ m max(b_r, −b_l)."""
    for v in np.linspace(-5, 5, 201):
        for t in (0.0, 1.0, 2.5):
            m = 1 + 0.2 * math.sin(t)
            d1 = m * v - dead_zone(v, t, DZ)
            assert abs(d1) <= m * 0.25 + 1e-12


def test_sat_and_sgn():
    assert [sgn(x) for x in (-2.0, 0.0, 3.0)] == [-1.0, 0.0, 1.0]
    assert [sat(x) for x in (-2.0, -0.5, 0.0, 0.7, 9.0)] == [-1.0, -0.5, 0.0, 0.7, 1.0]


def test_eta_2_7():
    assert eta(3.0, 3.0, 0.0) == 3.0
    assert eta(3.0, 3.0, 1.0) == pytest.approx(3.0 * math.exp(-3.0), rel=1e-15)
    assert eta(3.0, 3.0, 10.0, 1e-4) == 1e-4  # the floor


@pytest.mark.parametrize("es", [-3.0, -1.2, 0.0, 0.4, 2.999, 3.0])
def test_s_is_zero_inside_the_layer(es):
    """(2.9): |e_s(0)| ≤ ε = η(0) gives s(0) = 0 for any initial error inside the bound."""
    assert s_error(es, eta(3.0, 3.0, 0.0)) == 0.0


def test_s_outside_the_layer():
    assert s_error(4.0, 3.0) == pytest.approx(1.0)
    assert s_error(-5.0, 3.0) == pytest.approx(-2.0)


def test_initial_errors_inside_epsilon_give_s0_zero():
    rng = np.random.default_rng(1)
    lam, eps1, eps2 = 2.0, 1.0, 1.0
    for _ in range(1000):
        e1, e2 = rng.uniform(-eps1, eps1), rng.uniform(-eps2, eps2)
        assert s_error(lam * e1 + e2, eta(lam * eps1 + eps2, 3.0, 0.0)) == 0.0


def test_tanh2_over_s_limit_and_values():
    """Lemma 2.1: the limit at s = 0 is 0; elsewhere the plain formula."""
    assert tanh2_over_s(0.0, 0.1) == 0.0
    for s in (1e-12, -1e-9, 1e-7):
        assert abs(tanh2_over_s(s, 0.1)) < 1e-5
    for s, e in ((0.3, 0.1), (-2.0, 0.5), (1e-3, 1e-2)):
        assert tanh2_over_s(s, e) == pytest.approx(math.tanh(s / e) ** 2 / s, rel=1e-12)
    # continuity across the series switch at |s/η| = 1e-6
    x = 1e-6 * 0.1
    assert tanh2_over_s(x * (1 - 1e-9), 0.1) == pytest.approx(tanh2_over_s(x * (1 + 1e-9), 0.1))


def test_m_of_b_lemma_2_2():
    """m = atanh(1/√b); 1 − b tanh²(x) < 0 exactly for |x| > m.

    Remark 2.8 prints m = 0.099 for b = 100; the formula gives 0.1003 (a rounding slip)."""
    assert m_of_b(100.0) == pytest.approx(math.atanh(0.1), rel=1e-12)
    assert abs(m_of_b(100.0) - 0.099) < 2e-3
    for b in (1.5, 5.0, 100.0):
        m = m_of_b(b)
        assert 1 - b * math.tanh(m) ** 2 == pytest.approx(0.0, abs=1e-12)
        assert 1 - b * math.tanh(1.01 * m) ** 2 < 0 < 1 - b * math.tanh(0.99 * m) ** 2


def test_reference_derivatives():
    r = ref.make_reference([1.0, 1.0], [1.0, 1.5], [0.0, 0.0])
    for t in (0.0, 0.7, 4.0):
        assert ref.derivative(r, t, 0) == pytest.approx(math.sin(t) + math.sin(1.5 * t))
        assert ref.derivative(r, t, 1) == pytest.approx(math.cos(t) + 1.5 * math.cos(1.5 * t))
        assert ref.derivative(r, t, 2) == pytest.approx(-math.sin(t) - 2.25 * math.sin(1.5 * t))


def _loop(reference: ref.Reference, outputs: int = 1) -> ClosedLoop:
    return ClosedLoop(name="probe", states=["x"], signals=[], params=(), integrate=None,
                      initial=None, n_plant=1, reference=reference, outputs=outputs)  # fmt: skip


def test_the_reference_table_holds_each_stage_times_reference():
    """Row 3n + j is y_d^(r) at t_n + (0, dt/2, dt)[j], as the loop computes its stage times,
    bit for bit; a loop with another reference (dataclasses.replace) tabulates its own."""
    r = ref.make_reference([1.0, 0.5], [1.0, 2.0], [0.0, 0.3])
    dt, n_steps = 0.01, 50
    loop = _loop(r)
    R = loop.reference_table(dt, n_steps)
    assert R.shape == (3 * n_steps + 1, 1, ref.ORDERS)
    for n in (0, 17, n_steps - 1):
        t = n * dt
        for j, ts in enumerate((t, t + 0.5 * dt, t + dt)):
            assert [R[3 * n + j, 0, k] for k in range(3)] == [ref.derivative(r, ts, k)
                                                              for k in range(3)]  # fmt: skip
    assert R[3 * n_steps, 0, 1] == ref.derivative(r, n_steps * dt, 1)  # t = T: the last row
    doubled = ref.make_reference([2.0, 1.0], [1.0, 2.0], [0.0, 0.3])
    other = dataclasses.replace(loop, reference=doubled)
    assert np.array_equal(other.reference_table(dt, n_steps), 2.0 * R)  # ×2 is exact
    assert loop.reference_table(dt, n_steps) is R


def test_a_reference_naming_an_output_the_loop_lacks_is_refused():
    two = ref.make_reference([1.0, 1.0], [1.0, 1.0], [0.0, 0.0], channel=[0, 1])
    with pytest.raises(ValueError, match="names output 1, the plant has 1"):
        _loop(two).reference_table(0.01, 10)
    assert _loop(two, outputs=2).reference_table(0.01, 10).shape == (31, 2, ref.ORDERS)


SCHEMES = ["chapter2", "chapter3", "chapter4", "chapter5", "chapter5_error", "chapter6",
           "classical", "scalar"]  # fmt: skip


@pytest.mark.parametrize("scheme", SCHEMES)
def test_each_loop_writes_its_signals_by_name_never_by_a_counted_position(scheme):
    """``SIG.name`` is the name's column in ``SIGNALS`` (so inserting a name moves every
    column with it), and no loop writes or reads a signal column by a literal number."""
    import importlib
    import inspect
    import re

    from ailc_cli.engine.loop import columns

    module = importlib.import_module(f"ailc_cli.schemes.{scheme}")
    assert tuple(module.SIG) == tuple(range(len(module.SIGNALS)))
    assert all(getattr(module.SIG, n) == i for i, n in enumerate(module.SIGNALS))
    assert columns(["a", "b"]).b == 1
    literal = re.findall(r"\b(?:sig|out)\[\s*\d", inspect.getsource(module))
    assert literal == [], literal


def test_two_checkouts_of_the_same_sources_share_the_jit_cache(tmp_path):
    """numba files a cached function under its source's absolute folder; ailc's locator
    (ailc_cli/engine/jitcache.py) under its place in the package, so a fresh clone (or a cluster's
    install) reads what another checkout of the same sources compiled."""
    import os
    import shutil
    import subprocess
    import sys

    import ailc_cli

    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "NUMBA_CACHE_LOCATOR_CLASSES")}  # fmt: skip
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    code = ("import ailc_cli; from ailc_cli.components.boundary_layer import sat; sat(0.5); "
            "s = sat.stats; "
            "print(ailc_cli.__file__, s.cache_path, sum(s.cache_hits.values()), "
            "sum(s.cache_misses.values()))")  # fmt: skip
    seen = []
    for name in ("a", "b"):
        root = tmp_path / name
        shutil.copytree(ailc_cli.PACKAGE_DIR, root / "ailc_cli",
                        ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
        run_env = {**env, "PYTHONPATH": str(root)}
        out = subprocess.run([sys.executable, "-c", code], env=run_env, cwd=root,
                             capture_output=True, text=True, check=True).stdout  # fmt: skip
        where, path, hits, misses = out.split()
        assert where == str(root / "ailc_cli" / "__init__.py")
        seen.append((path, int(hits), int(misses)))
    (path_a, hits_a, misses_a), (path_b, hits_b, misses_b) = seen
    key = ailc_cli._source_hash()
    assert path_a == path_b == str(tmp_path / "cache" / "ailc" / "numba" / f"ailc-{key}" /
                                   "ailc_cli_components")  # fmt: skip
    assert (hits_a, misses_a) == (0, 1) and (hits_b, misses_b) == (1, 0)  # b compiled nothing


LOOPS = [("chapter2", []), ("chapter3", []), ("chapter3", ["law=p_type"]), ("chapter4", []),
         ("chapter5", []), ("chapter5_error", []), ("chapter6", []), ("scalar", [])]  # fmt: skip


def test_every_function_numba_compiles_is_in_a_module_the_cache_key_covers():
    """Each compiled function of the package (a numba dispatcher) and each plain function that
    a loop compiles (a scheme's rhs, update and clock) is defined in one of
    :func:`ailc_cli.compiled_modules`, whose sources key the cache: an edit to any of them
    moves the cache, so no loop runs code compiled from older sources."""
    import importlib
    import pkgutil
    from pathlib import Path

    from numba.core.registry import CPUDispatcher

    import ailc_cli
    from ailc_cli.running.experiment import build_loop, compose

    hashed = set(ailc_cli.compiled_modules())
    seen = 0
    for info in pkgutil.walk_packages(ailc_cli.__path__, "ailc_cli."):
        module = importlib.import_module(info.name)
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher) and value.py_func.__module__ == info.name:
                assert Path(module.__file__) in hashed, (info.name, value.py_func.__name__)
                seen += 1
    assert seen > 50  # the walk found the package's compiled functions
    for config, overrides in LOOPS:
        loop = build_loop(compose(config, overrides)).integrate
        for func in (loop._rhs, loop._update, loop._clock):
            func = getattr(func, "py_func", func)
            assert Path(func.__code__.co_filename) in hashed, (config, func.__name__)


def test_numba_imported_before_ailc_still_caches_in_the_keyed_folder(tmp_path):
    """numba reads NUMBA_CACHE_DIR when it is imported: a script or notebook that imports numba
    first (benchmarks/bench.py does) must still cache the package's loops in the folder keyed by
    their sources, not beside the files, where a loop is keyed by its own file alone and an edit
    to a function it inlines ran the old code."""
    import os
    import subprocess
    import sys

    import ailc_cli

    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "NUMBA_CACHE_LOCATOR_CLASSES")}  # fmt: skip
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    code = ("import numba; from numba.core import config; assert not config.CACHE_DIR; "
            "import ailc_cli; from ailc_cli.components.boundary_layer import sat; sat(0.5); "
            "print(config.CACHE_DIR, sat.stats.cache_path)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()  # fmt: skip
    keyed = tmp_path / "cache" / "ailc" / "numba" / f"ailc-{ailc_cli._source_hash()}"
    assert out == [str(keyed), str(keyed / "ailc_cli_components")]
    # only the cache's two settings are set: one the script made in code before stays (here
    # numba's switch that leaves every function uncompiled)
    code = ("import numba; numba.config.DISABLE_JIT = True; import ailc_cli; "
            "from ailc_cli.components.boundary_layer import sat; from numba import config; "
            "print(config.DISABLE_JIT, type(sat).__name__, config.CACHE_DIR)")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.split()  # fmt: skip
    assert out == ["True", "function", str(keyed)]


def test_the_jit_cache_folder_is_keyed_by_the_sources_of_the_compiled_modules(tmp_path):
    """An edit to a compiled module of the package (here a helper that the loops call and
    inline) moves numba's cache to another folder: numba keys a cached function by its own
    file alone, and a loop holds the code of the functions it calls."""
    import os
    import shutil
    import subprocess
    import sys

    import ailc_cli

    copy = tmp_path / "ailc_cli"
    shutil.copytree(ailc_cli.PACKAGE_DIR, copy, ignore=shutil.ignore_patterns("__pycache__"))
    key = ailc_cli._source_hash(copy)
    assert key == ailc_cli._source_hash()
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    code = "import os, ailc_cli; print(os.environ['NUMBA_CACHE_DIR'])"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout.strip()  # fmt: skip
    assert out == str(tmp_path / "cache" / "ailc" / "numba" / f"ailc-{key}")
    # a cache folder the environment names (as cluster sites do) is keyed inside it, once: a
    # worker that inherits the keyed folder keeps it
    mine = tmp_path / "site-cache"
    code = (
        "import os, subprocess, sys, ailc_cli; print(os.environ['NUMBA_CACHE_DIR']); "
        "print(subprocess.run([sys.executable, '-c', 'import os, ailc_cli; "
        'print(os.environ["NUMBA_CACHE_DIR"])\'], capture_output=True, text=True).stdout)'
    )
    out = subprocess.run([sys.executable, "-c", code], env={**env, "NUMBA_CACHE_DIR": str(mine)},
                         capture_output=True, text=True, check=True).stdout.split()  # fmt: skip
    assert out == [str(mine / f"ailc-{key}")] * 2
    helper = copy / "components" / "boundary_layer.py"
    helper.write_text(helper.read_text() + "\n# an edit\n")
    edited = ailc_cli._source_hash(copy)
    assert edited != key
    # a scheme's rhs is compiled into the loop (cached under engine/loop.py) though its module
    # does not import numba: an edit to it moves the cache too
    scheme = copy / "schemes" / "chapter2.py"
    assert b"from numba import" not in scheme.read_bytes()
    scheme.write_text(scheme.read_text() + "\n# an edit\n")
    assert ailc_cli._source_hash(copy) not in (key, edited)
    # a module outside the compiled layers that imports no numba does not
    cli = copy / "cli" / "help.py"
    assert b"numba" not in cli.read_bytes()
    before = ailc_cli._source_hash(copy)
    cli.write_text(cli.read_text() + "\n# an edit\n")
    assert ailc_cli._source_hash(copy) == before
