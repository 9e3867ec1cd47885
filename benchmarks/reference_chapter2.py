"""An independent high-accuracy reference of chapter 2, experiment 1, iteration k = 1, by jitcdde.

What. The closed loop of ``ailc run chapter2`` (exp 1, k = 1, x0 = [0.2, 1.3]) written out once
more, symbolically, and integrated by jitcdde (Shampine-Thompson's DDE method around the
Bogacki-Shampine 3(2) pair: adaptive, error-controlled, compiled C), at atol = rtol = 1e-8, 1e-9
and 1e-10 (a floored eta: 1e-9, 1e-10, 1e-11). The loop turns stiff from t ~ 4.8 on, where
e_s slides along the edge of the boundary layer |e_s| = eta(t) while eta(t) = 3 e^{-3t}
shrinks: ailc's fixed-step RK4 goes wrong there, the adaptive solver takes the small steps the
loop needs. Nothing of ailc is
imported (its numbers are read from the YAMLs); the model, with x = (x1, x2), y_d = sin t:

  plant (2.56)  x1' = x2,  x2' = -(x1 + x2) th + exp(-th (x1(t-tau)^2 + x2(t-tau)^2)) + g u + d,
                th = |cos t|, g = g_sign (g0 + g_amp sin t), d = d_amp sin t,
                tau = tau_amp (1 + sin t); x(t) = x0 for t <= 0 (a constant history)
  layer (2.6-8) e1 = x1 - sin t, e2 = x2 - cos t, e_s = lam e1 + e2,
                eta = max(eps e^{-K t}, eta_min), eps = lam epsilon_1 + epsilon_2,
                s = 0 if |e_s| <= eta, else e_s - eta sgn(e_s)
  law (2.22-24) mu = lam e2 + K e_s + sin t,  w = (b/2) tanh^2(s/eta)/s (e1^2 + e2^2)
                (w = (b/2)(s/eta^2)(e1^2 + e2^2) for |s/eta| < 1e-6, as ailc continues it),
                Phi = [1, mu + w h1^2, s, w h2^2], beta_hat = q s Phi (k = 1: beta_hat_0 = 0),
                v = -beta_hat . Phi - K1 s
  dead zone     u = m (v - b_r) for v >= b_r, m (v - b_l) for v <= b_l, else 0,
  (2.3)         m = m0 + m_amp sin(m_omega t)

The branches (|e_s| <= eta, the dead zone, the history for t - tau <= 0) are symengine
Piecewise, |cos t| is Abs, the floor is Max: all exact, compiled to C conditionals, no smoothing.
The history: jitcdde keeps its past as Hermite anchors; ``constant_past`` + ``adjust_diff``
fixes the slope of the last anchor to f(0) (a dent of width 1e-10 before t = 0), and the
delayed states read x0 explicitly whenever t - tau(t) <= 0, so the dent is never read and the
history is exactly the constant x0. (``step_on_discontinuities`` refuses time-varying delays;
``integrate_blindly`` takes fixed steps without error control: neither fits a reference.)

Writes (numbers: ``--help``; the second with a floor eta_min on eta, over [0, 10]):

  tests/data/chapter2_exp1_k1_reference.npz            eta_min = 0, t = arange(6001) * 1e-3,
                                                       tol 1e-10 (spread against 1e-9)
  tests/data/chapter2_exp1_k1_reference_floor1e-7.npz  eta_min = 1e-7, t = arange(10001) * 1e-3,
                                                       tol 1e-11 (spread against 1e-10)

with float64 arrays t, x1, x2 (the tightest tolerance, sampled on t) and 0-d arrays rtol,
atol, eta_min, x0 (shape (2,)), tolerances, spread_A_B (max |dx| over both states between the
two tightest tolerances on [A, B], "p" for the decimal point: spread_4p8_5p0), wall_seconds,
and a string ``model``. The floor needs 1e-11: there e_s slides along the layer's edge on
[4.84, ~6.2], leaves it far (|e_s| ~ 1e6 eta), comes back (~7.2-8.3) and leaves again, and
1e-9 against 1e-10 differ by ~2e-4 on [5, 10] (1e-10 against 1e-11: 1.1e-7).

How to run (jitcdde is *not* a dependency of ailc: install it in a venv of its own; it needs a C
compiler, and compiles the loop into a temporary directory):

    python3 -m venv /tmp/jitc && /tmp/jitc/bin/pip install jitcdde numpy symengine
    /tmp/jitc/bin/python benchmarks/reference_chapter2.py              # both files (~25 min)
    /tmp/jitc/bin/python benchmarks/reference_chapter2.py --only main  # eta_min = 0, [0, 6]
    /tmp/jitc/bin/python benchmarks/reference_chapter2.py --only floor --floors 1e-7 3e-7 1e-6
        # which floors jitcdde resolves over [0, 10]; writes the file of the first floor only

Cost (2 cores): eta_min = 0 on [0, 6], ~1 min per tolerance, 2 GB; eta_min = 1e-7 on [0, 10],
~5-8 min per tolerance (~20 min) and up to ~12 GB of memory (jitcdde keeps every anchor of the
last max_delay = 1, and its steps are ~1e-9 while e_s slides along the layer's edge).

Compare with ailc (in ailc's own venv):

    simulate('chapter2', ['x0=[0.2,1.3]', 'iterations=1', 'T=6', 'dt=1e-4', 'solver=rk4'])
    -> its[0].Y[::10, :2] against (x1, x2) on t: <= 3e-9 on [0, 4.5] (RK4's error at dt = 1e-4
    and this file's own ~2e-9); at t = 4.841, where e_s lands on the layer's edge, the RK4 loop
    leaves the reference at once (> 1e-4, then ~5e-2).
"""

from __future__ import annotations

import argparse
import contextlib
import re
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

try:
    import symengine as se
    from jitcdde import UnsuccessfulIntegration, jitcdde, t, y
except ImportError:  # pragma: no cover - a benchmark, not part of ailc
    sys.exit(
        "needs jitcdde and symengine in a venv of their own: "
        "python3 -m venv /tmp/jitc && /tmp/jitc/bin/pip install jitcdde numpy symengine"
    )

ROOT = Path(__file__).resolve().parents[1]
CONF = ROOT / "conf"
OUT = ROOT / "tests" / "data"
X0 = (0.2, 1.3)
MAX_DELAY = 1.0  # tau(t) = tau_amp (1 + sin t) <= 2 tau_amp = 1
DT_OUT = 1e-3


def flat_yaml(path: Path) -> dict:
    """The top-level ``key: scalar`` lines of a YAML file (numbers and null only)."""
    out = {}
    for line in path.read_text().splitlines():
        m = re.match(r"^([A-Za-z_]\w*):\s*([^#{\[]*?)\s*(#.*)?$", line)
        if m and m.group(2):
            v = m.group(2)
            try:
                out[m.group(1)] = None if v == "null" else float(v)
            except ValueError:
                out[m.group(1)] = v
    return out


def parameters() -> dict:
    """The numbers of exp 1 from conf/ (chapter2.yaml, plant/chapter2.yaml,
    actuator/dead_zone.yaml, law/aillc_ch2.yaml)."""
    top = flat_yaml(CONF / "chapter2.yaml")
    plant = flat_yaml(CONF / "plant" / "chapter2.yaml")
    act = flat_yaml(CONF / "actuator" / "dead_zone.yaml")
    law = flat_yaml(CONF / "law" / "aillc_ch2.yaml")
    exp1 = (CONF / "chapter2" / "exp" / "1.yaml").read_text()
    if "reference: {amplitude: [1.0], omega: [1.0], phase: [0.0]}" not in exp1:
        sys.exit("conf/chapter2/exp/1.yaml no longer says y_d = sin t: revisit this script")
    eps = top["epsilon"]
    if eps is None:
        eps = top["lam"] * top["epsilon_1"] + top["epsilon_2"]
    P = {k: top[k] for k in ("lam", "K", "K1", "b", "h1", "h2")}
    P.update(eps=eps, q=law["q"])
    P.update({k: plant[k] for k in ("g0", "g_amp", "d_amp", "tau_amp", "g_sign")})
    P.update({k: act[k] for k in ("m0", "m_amp", "m_omega", "b_r", "b_l")})
    return P


def model_text(P: dict, eta_min: float, x0=X0) -> str:
    p = {k: f"{v:g}" for k, v in P.items()}
    return (
        "chapter 2 exp 1, iteration k = 1, as ailc models it; y_d = sin t;\n"
        "x1' = x2, x2' = -(x1+x2) th + exp(-th (x1(t-tau)^2 + x2(t-tau)^2)) + g u + d,\n"
        f"th = |cos t|, g = {p['g_sign']} ({p['g0']} + {p['g_amp']} sin t), "
        f"d = {p['d_amp']} sin t, tau = {p['tau_amp']} (1 + sin t), x(t <= 0) = x0 = {list(x0)};\n"
        f"e1 = x1 - sin t, e2 = x2 - cos t, e_s = {p['lam']} e1 + e2, "
        f"eta = max({p['eps']} exp(-{p['K']} t), {eta_min:g}),\n"
        "s = 0 if |e_s| <= eta else e_s - eta sgn(e_s);\n"
        f"mu = {p['lam']} e2 + {p['K']} e_s + sin t, w = {P['b'] / 2:g} tanh^2(s/eta)/s "
        "(e1^2 + e2^2) (s/eta^2 for |s/eta| < 1e-6),\n"
        f"Phi = [1, mu + {p['h1']}^2 w, s, {p['h2']}^2 w], beta_hat = {p['q']} s Phi, "
        f"v = -beta_hat.Phi - {p['K1']} s;\n"
        f"u = m (v - {p['b_r']}) if v >= {p['b_r']}, m (v - ({p['b_l']})) if v <= {p['b_l']}, "
        f"else 0, m = {p['m0']} + {p['m_amp']} sin({p['m_omega']} t).\n"
        "jitcdde (Bogacki-Shampine 3(2), adaptive), atol = rtol; x1, x2 of the tightest "
        "tolerance, Hermite-interpolated onto t."
    )


def build(P: dict, x0=X0):
    """The closed loop as a jitcdde, compiled once; eta_min is a control parameter."""
    eta_min = se.Symbol("eta_min")
    h = {n: se.Symbol(n) for n in "e1 e2 es eta s w mu P2 P4 v u x1t x2t th".split()}
    S, C = se.sin(t), se.cos(t)
    td = t - P["tau_amp"] * (1 + S)  # t - tau(t)
    x = h["eta"]
    sat_s = se.Piecewise((0, se.Abs(h["es"]) <= x), (h["es"] - x, h["es"] > 0),
                         (h["es"] + x, True))  # fmt: skip
    tanh2_over_s = se.Piecewise((h["s"] / x**2, se.Abs(h["s"] / x) < 1e-6),
                                (se.tanh(h["s"] / x) ** 2 / h["s"], True))  # fmt: skip
    m = P["m0"] + P["m_amp"] * se.sin(P["m_omega"] * t)
    helpers = [
        (h["e1"], y(0) - S),
        (h["e2"], y(1) - C),
        (h["es"], P["lam"] * h["e1"] + h["e2"]),
        (h["eta"], se.Max(P["eps"] * se.exp(-P["K"] * t), eta_min)),
        (h["s"], sat_s),
        (h["w"], 0.5 * P["b"] * tanh2_over_s * (h["e1"] ** 2 + h["e2"] ** 2)),
        (h["mu"], P["lam"] * h["e2"] + P["K"] * h["es"] + S),  # - y_d'' = + sin t
        (h["P2"], h["mu"] + h["w"] * P["h1"] ** 2),
        (h["P4"], h["w"] * P["h2"] ** 2),
        (h["v"], -P["q"] * h["s"] * (1 + h["P2"] ** 2 + h["s"] ** 2 + h["P4"] ** 2)
                 - P["K1"] * h["s"]),  # fmt: skip
        (h["u"], m * se.Piecewise((h["v"] - P["b_r"], h["v"] >= P["b_r"]),
                                  (h["v"] - P["b_l"], h["v"] <= P["b_l"]), (0, True))),
        (h["x1t"], se.Piecewise((x0[0], td <= 0), (y(0, td), True))),
        (h["x2t"], se.Piecewise((x0[1], td <= 0), (y(1, td), True))),
        (h["th"], se.Abs(C)),
    ]  # fmt: skip
    g = P["g_sign"] * (P["g0"] + P["g_amp"] * S)
    f = [
        y(1),
        -(y(0) + y(1)) * h["th"] + se.exp(-h["th"] * (h["x1t"] ** 2 + h["x2t"] ** 2))
        + g * h["u"] + P["d_amp"] * S,
    ]  # fmt: skip
    dde = jitcdde(f, helpers=helpers, n=2, max_delay=MAX_DELAY, control_pars=[eta_min],
                  verbose=False)  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):  # not setuptools' cwd here
        dde.compile_C(simplify=False)
    return dde


def solve(dde, eta_min: float, T: float, tol: float, x0=X0):
    """x on the grid arange(T/DT_OUT + 1) * DT_OUT; (t, X, wall seconds, reached T or the
    failure's time and message)."""
    n = int(round(T / DT_OUT))
    tg = np.arange(n + 1) * DT_OUT
    X = np.full((n + 1, 2), np.nan)
    X[0] = x0
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The spline already contains points")
        dde.constant_past(list(x0), time=0.0)  # also resets the integrator
    dde.set_parameters(eta_min)
    dde.set_integration_parameters(
        atol=tol, rtol=tol, first_step=1e-4, min_step=1e-15, max_step=DT_OUT,
        pws_atol=1e-2 * tol, pws_rtol=1e-2 * tol,  # tau(t) -> 0 at t = 3pi/2: past within step
    )  # fmt: skip
    dde.adjust_diff(shift_ratio=1e-10)
    t0 = time.perf_counter()
    failure = None
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The target time is smaller")
        for i in range(1, n + 1):
            try:
                X[i] = dde.integrate(tg[i])
            except UnsuccessfulIntegration as err:
                failure = (float(tg[i - 1]), str(err).strip().splitlines()[0])
                break
    return tg, X, time.perf_counter() - t0, failure


def floor_name(a: float) -> str:
    """1e-07 -> 1e-7 (the file name's spelling)."""
    return f"{a:g}".replace("e-0", "e-")


def spread(tg, Xa, Xb, lo, hi) -> float:
    m = (tg >= lo - 1e-12) & (tg <= hi + 1e-12)
    return float(np.nanmax(np.abs(Xa[m] - Xb[m])))


def run(dde, P, eta_min, T, tols, windows, path: Path | None, log=print):
    """Solve at every tolerance, print the spreads, write ``path`` from the tightest."""
    sols = {}
    for tol in tols:
        tg, X, wall, failure = solve(dde, eta_min, T, tol)
        sols[tol] = (X, wall, failure)
        msg = f"failed at t = {failure[0]:.4f}: {failure[1]}" if failure else "reached T"
        log(f"  eta_min = {eta_min:g}, tol = {tol:g}: {wall:7.1f} s, {msg}")
    tight = sorted(tols)[:2]  # the two tightest
    (Xa, wall_a, fa), (Xb, _, fb) = sols[tight[0]], sols[tight[1]]
    spreads = {}
    for key, lo, hi in windows:
        spreads[key] = spread(tg, Xa, Xb, lo, hi)
        loose = [f"{spread(tg, sols[tol][0], Xa, lo, hi):.2e} ({tol:g})"
                 for tol in sorted(tols)[1:]]  # fmt: skip
        log(f"  max |dx| on [{lo:g}, {hi:g}] against {tight[0]:g}: " + ", ".join(loose))
    es = P["lam"] * (Xa[:, 0] - np.sin(tg)) + Xa[:, 1] - np.cos(tg)
    eta = np.maximum(P["eps"] * np.exp(-P["K"] * tg), eta_min)
    ratio = np.abs(es) / eta
    for lo, hi in [(4.0, 4.8), (4.8, 5.0), (5.0, 5.5), (5.5, 6.0), (6.0, 8.0), (8.0, 10.0)]:
        mk = (tg >= lo) & (tg <= hi) & np.isfinite(ratio)
        if lo < tg[-1] and mk.any():
            log(
                f"  |e_s|/eta on [{lo:g}, {hi:g}]: min {ratio[mk].min():.4g}, "
                f"median {np.median(ratio[mk]):.4g}, max {ratio[mk].max():.4g}"
            )
    ok = fa is None and fb is None and max(spreads.values()) <= 1e-6
    if path is not None and fa is None:
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(
            path, t=tg, x1=Xa[:, 0], x2=Xa[:, 1], rtol=np.array(tight[0]),
            atol=np.array(tight[0]), eta_min=np.array(float(eta_min)), x0=np.array(X0),
            tolerances=np.array(sorted(tols)), wall_seconds=np.array(wall_a),
            model=np.array(model_text(P, eta_min)), **{k: np.array(v) for k, v in spreads.items()},
        )  # fmt: skip
        log(f"  wrote {path} ({path.stat().st_size / 1e3:.0f} kB)")
    return ok, spreads


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", choices=("main", "floor"), help="one of the two references")
    ap.add_argument(
        "--tols",
        type=float,
        nargs="+",
        default=[1e-8, 1e-9, 1e-10],
        help="atol = rtol of each solution of eta_min = 0 (the tightest is written)",
    )
    ap.add_argument(
        "--floor-tols",
        type=float,
        nargs="+",
        default=[1e-9, 1e-10, 1e-11],
        help="the same for the floors (1e-9 against 1e-10 does not resolve 1e-7)",
    )
    ap.add_argument(
        "--floors",
        type=float,
        nargs="+",
        default=[1e-7],
        help="eta_min of the floored references over [0, 10] (the first is written)",
    )
    ap.add_argument("--out", type=Path, default=OUT, help="directory of the .npz files")
    args = ap.parse_args(argv)
    P = parameters()
    t0 = time.perf_counter()
    dde = build(P)
    print(f"compiled in {time.perf_counter() - t0:.1f} s; parameters: {P}")
    if args.only in (None, "main"):
        print("eta_min = 0 (today's chapter 2), t in [0, 6]:")
        windows = [
            ("spread_0_4p8", 0, 4.8),
            ("spread_4p8_5p0", 4.8, 5.0),
            ("spread_5p0_6p0", 5.0, 6.0),
            ("spread_0_6", 0, 6),
        ]
        run(dde, P, 0.0, 6.0, args.tols, windows, args.out / "chapter2_exp1_k1_reference.npz")
    if args.only in (None, "floor"):
        for j, floor in enumerate(args.floors):
            print(f"eta_min = {floor:g}, t in [0, 10]:")
            name = f"chapter2_exp1_k1_reference_floor{floor_name(floor)}.npz"
            windows = [("spread_0_5", 0, 5), ("spread_5_10", 5, 10), ("spread_0_10", 0, 10)]
            path = args.out / name if j == 0 else None
            ok, _ = run(dde, P, floor, 10.0, args.floor_tols, windows, path)
            print(f"  resolved over [0, 10] with spreads <= 1e-6: {'yes' if ok else 'NO'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
