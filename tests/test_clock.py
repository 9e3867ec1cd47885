"""The clock (ailc_cli/components/clock.py): a loop's functions of t alone, formed once per run at
RK4's stage times, and the optional ``clock`` of a plant or actuator module (the book's dead
zone, which has one, against one of t: tests/test_own_actuators.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ailc_cli.engine.loop import steps
from ailc_cli.running.experiment import build_loop, compose
from tests.test_extending import _ailc, _example, _metric, own_folder
from tests.test_own_actuators import _traces


def test_the_clock_table_holds_the_clock_at_each_stage_time():
    """Rows 3n, 3n + 1, 3n + 2 of chapter 2's table are its clock at t_n, t_n + dt/2, t_n + dt
    to the bit, and the clock holds η(t) (2.7), τ(t) twice, then (2.56)'s |cos t|, g(t), d(t)
    and the dead zone's m(t) (2.3), each against its formula."""
    cfg = compose("chapter2", ["exp=1", "dt=0.01", "T=2"])
    loop = build_loop(cfg)
    dt, n_steps = float(cfg.dt), steps(cfg.T, cfg.dt)
    table = loop.clock_table(dt, n_steps)
    assert table.shape == (3 * n_steps + 1, loop.n_clock) == (3 * n_steps + 1, 7)
    assert loop.clock_table(dt, n_steps) is table  # once per run
    plant, dz = cfg.plant, cfg.actuator
    eps = loop.info["epsilon"]
    for n in (0, 1, 57, n_steps - 1):
        t = n * dt
        for row, ts in ((3 * n, t), (3 * n + 1, t + 0.5 * dt), (3 * n + 2, t + dt)):
            assert np.array_equal(table[row], loop.clock_at(ts))
            expected = [max(eps * math.exp(-cfg.K * ts), loop.info["eta_min"]),
                        plant.tau_amp * (1 + math.sin(ts)), plant.tau_amp * (1 + math.sin(ts)),
                        abs(math.cos(ts)), plant.g0 + plant.g_amp * math.sin(ts),
                        plant.d_amp * math.sin(ts),
                        dz.m0 + dz.m_amp * math.sin(dz.m_omega * ts)]  # fmt: skip
            assert table[row] == pytest.approx(expected, rel=1e-15, abs=1e-17)
    assert np.array_equal(table[-1], loop.clock_at(n_steps * dt))


# Plant (2.56) written again as a module of one's own: with CLOCK its functions of t alone from
# a clock, without it from t; the book's arithmetic either way, so all three routes (the book's
# module, these two) must run bit for bit alike.
PLANT_256 = """
import math
from typing import NamedTuple
from numba import njit

from ailc_cli.components.plant import FORM_3_59

FORM = FORM_3_59


class P256(NamedTuple):
    g0: float
    g_amp: float
    d_amp: float
    tau_amp: float


def make(node, g_sign):
    return P256(node.g0, node.g_amp, node.d_amp, node.tau_amp)


@njit(cache=True)
def taus(t, P):
    tau = P.tau_amp * (1.0 + math.sin(t))
    return tau, tau


@njit(cache=True)
def f(theta, x1, x2, x1_tau, x2_tau):
    return -(x1 + x2) * theta + math.exp(-theta * (x1_tau * x1_tau + x2_tau * x2_tau))
"""
WITH_T = """

@njit(cache=True)
def accel(t, x1, x2, x1_tau, x2_tau, u, rand, P):
    g = P.g0 + P.g_amp * math.sin(t)
    return f(math.fabs(math.cos(t)), x1, x2, x1_tau, x2_tau) + g * u + P.d_amp * math.sin(t)
"""
WITH_CLOCK = """

@njit(cache=True)
def clock(t, P):
    return math.fabs(math.cos(t)), P.g0 + P.g_amp * math.sin(t), P.d_amp * math.sin(t)


@njit(cache=True)
def accel(c, x1, x2, x1_tau, x2_tau, u, rand, P):
    return f(c[0], x1, x2, x1_tau, x2_tau) + c[1] * u + c[2]
"""
# The same clock giving numpy floats (accepted: numba stores them as it stores floats).
WITH_NUMPY_CLOCK = WITH_CLOCK.replace(
    "return math.fabs(math.cos(t)),", "return np.float64(math.fabs(math.cos(t))),"
).replace("@njit(cache=True)\ndef clock", "import numpy as np\n\n\n@njit(cache=True)\ndef clock")


@pytest.mark.parametrize("scheme", ["chapter2", "classical"])
def test_a_plant_with_or_without_a_clock_runs_as_the_books(tmp_path, scheme):
    """(2.56) as the book's module (with a clock, inlined), as a module of one's own with a
    clock (of floats, or of numpy floats) and as one of t (called, not inlined): the same
    traces to the bit, under chapter 2's controller and the classical P-type law."""
    law = ["law=p_type"] if scheme == "classical" else []
    common = ["exp=1", "iterations=2", "T=3", "x0=[0.2,1.3]", "solver=rk4", *law]
    runs = {}
    for name, source in (("t", WITH_T), ("clock", WITH_CLOCK), ("numpy", WITH_NUMPY_CLOCK)):
        folder = own_folder(tmp_path / name, "plant", "chapter2", f"p256_{name}",
                            PLANT_256 + source)  # fmt: skip
        for plant in (["plant=chapter2"] if name == "t" else []) + ["plant=mine"]:
            run = tmp_path / f"run_{name}_{plant.removeprefix('plant=')}"
            r = _ailc(folder, ["run", "chapter2", "user=.", plant, *common,
                               f"hydra.run.dir={run}"])  # fmt: skip
            assert r.returncode == 0, r.stderr
            runs[f"{name} {plant}"] = run
    metric = "int_e1_sq" if scheme == "classical" else "int_s2"
    learned = _metric(runs["t plant=chapter2"], metric)
    assert len(learned) == 2 and learned[1] != learned[0]
    book = _traces(runs.pop("t plant=chapter2") / "traces.h5")
    assert any(k.endswith("/x1") for k in book)
    for name, run in runs.items():
        mine = _traces(run / "traces.h5")
        assert mine.keys() == book.keys(), name
        for key in book:
            assert np.array_equal(mine[key], book[key]), (name, key)


@pytest.mark.parametrize(("returns", "told"), [
    ("math.sin(t)", "clock(t, P) must return a non-empty tuple of floats, got 0.0"),
    ("()", "clock(t, P) must return a non-empty tuple of floats, got ()"),  # numba: getitem
    ("(math.sin(t), math.log(t))", "clock(t, P) raised ValueError at t = 0 (math domain error)"),
])  # fmt: skip
def test_a_clock_that_is_not_a_tuple_of_floats_is_refused(tmp_path, returns, told):
    """The loop reads a clock's values by position, unchecked: a clock returning one float or
    nothing, or raising at t = 0, is refused before anything runs, naming the file and the
    function."""
    folder = _example(tmp_path)
    source = folder / "pendulum.py"
    source.write_text(source.read_text() + "\n\n@njit(cache=True)\ndef clock(t, P):\n"
                      f"    return {returns}\n")  # fmt: skip
    r = _ailc(folder, ["run", "chapter3", "user=.", "plant=pendulum", "iterations=1"])
    assert r.returncode == 2, r.stderr
    assert told in r.stderr, r.stderr
    assert str(source) in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_a_plant_that_writes_its_clock_values_is_refused(tmp_path):
    """Under RK4 a module's ``c`` is a row of the run's clock table, shared by its iterations:
    an ``accel`` that writes into it (here scaling its gain in place) would change every later
    stage that reads the row. The table is read-only, so numba cannot compile the loop with
    such a module, and the run is refused before anything runs, naming the module."""
    folder = own_folder(tmp_path / "w", "plant", "chapter2", "p256_w",
                        PLANT_256 + WITH_CLOCK.replace("    return f(c[0]",
                                                       "    c[1] = 0.9 * c[1]\n"
                                                       "    return f(c[0]"))  # fmt: skip
    r = _ailc(folder, ["run", "chapter2", "user=.", "plant=mine", "iterations=1", "T=1",
                       "solver=rk4", f"hydra.run.dir={tmp_path / 'run'}"])  # fmt: skip
    assert r.returncode == 2, r.stderr
    assert "plant.module=p256_w: numba cannot compile the closed loop with it" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / "run" / "traces.h5").exists()


def test_a_clock_without_its_size_is_refused():
    """``loop_of`` refuses a clock without ``clock_size``: its ``C`` would have no columns, and
    the compiled loop writes and reads it unchecked (a red-team finding: the run went on, its
    numbers wrong)."""
    from ailc_cli.components.clock import plant_block
    from ailc_cli.engine.loop import loop_of, no_update
    from ailc_cli.schemes import chapter5

    with pytest.raises(ValueError, match="a clock needs the number of values it writes"):
        loop_of("t", "k", chapter5._rhs, no_update.py_func, clock=plant_block)
