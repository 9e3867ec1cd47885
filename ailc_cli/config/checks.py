"""Config checks that run before anything is simulated.

The experiment's defaults (its YAML files, with the same group choices) are the schema:

- keys: the composed config has exactly the keys of its defaults (``+key=...`` that adds a key
  is refused; ``~key`` is refused in ``jobs.check`` before composing);
- types: every leaf has the kind of its default for that key;
- numbers: every number of the config (outside ``hydra``), list elements included, is finite
  (no nan or ±inf, no integer too large for a float) — one rule for every key;
- lengths: a list the code indexes by position keeps its length: ``x0_interval`` (one
  [low, high] per state), ``observer.Q`` (one diagonal entry per observer state), ``K_c`` and
  ``observer.K_o`` (n = 2) keep their default's length, and ``reference.omega``, ``.phase`` and
  ``.channel`` have one entry per term of y_d, as many as ``reference.amplitude`` (the sum runs
  over the terms by position); ``reference.channel`` names only outputs the default has;
- ranges: the keys of :data:`RULES` lie in the ranges the book's schemes need, and the rules
  that tie keys together (T/dt, x0 against x0_interval, delays τ(t) ≥ 0 for all t, ...) hold;
- the observer LMI (5.11)/(6.10) has a solution when ``observer.gain=lmi``.

A violation raises :class:`ConfigError` with one line that names the key (its dotted path).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path

from omegaconf import DictConfig, ListConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from ailc_cli import PACKAGE_DIR
from ailc_cli.errors import ConfigError

# The experiments' YAML: conf/ at the top of a source checkout (an editable install), or the copy
# that a wheel ships inside the package (pyproject's package-dir: a non-editable install).
_SHIPPED = Path(PACKAGE_DIR) / "conf"
CONF_DIR = _SHIPPED if _SHIPPED.is_dir() else Path(PACKAGE_DIR).parent / "conf"
# The YAMLs' search paths name the package's conf folder through this variable; it is ailc's
# own, set here whatever the environment says (another value would compose other configs).
os.environ["AILC_CONF_DIR"] = str(CONF_DIR)


def option_folders(name: str, group: str) -> tuple[Path, Path]:
    """Where the options of ``group`` are for experiment ``name``, in Hydra's order: the
    experiment's own folder (``conf/NAME/GROUP``), then the shared one (``conf/GROUP``)."""
    return CONF_DIR / name / group, CONF_DIR / group


def _is_number(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _kind(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if _is_number(v):
        return "a number"
    if isinstance(v, str):
        return "a string"
    if isinstance(v, list | ListConfig):
        return "a list"
    return "a mapping"


# keys whose default is null or whose type varies, with their own rule below
_FREE_TYPE = {"x0", "rand", "epsilon"}


def check_types(cfg: DictConfig, defaults: DictConfig, prefix: str = "") -> None:
    """``cfg`` has the keys of ``defaults``, each leaf of the kind of its default."""
    added = [k for k in cfg if k not in defaults and f"{prefix}{k}" != "hydra"]
    if added:
        raise ConfigError(
            f"{prefix}{added[0]}: unknown key (adding a key is refused: the experiment's "
            "YAML files are its schema; `ailc run EXPERIMENT --help` lists its keys)"
        )
    for key, default in defaults.items():
        path = f"{prefix}{key}"
        if key == "hydra" or path in _FREE_TYPE:
            continue
        value = cfg[key]
        if isinstance(default, DictConfig):
            if not isinstance(value, DictConfig):
                raise ConfigError(f"{path}: expected a mapping, got {value!r}")
            check_types(value, default, prefix=f"{path}.")
            continue
        if default is None:
            continue
        want, got = _kind(default), _kind(value)
        if want != got:
            raise ConfigError(f"{path}: expected {want}, got {_show(value)}")
        if isinstance(default, ListConfig) and len(default) and _is_number(default[0]):
            if not all(_is_number(x) for x in value):
                raise ConfigError(f"{path}: expected a list of numbers, got {_show(value)}")


def _show(v) -> str:
    if isinstance(v, DictConfig | ListConfig):
        return str(OmegaConf.to_container(v))
    return repr(v)


def _positive(v) -> str | None:
    return None if v > 0 and math.isfinite(v) else "a finite number > 0"


def _non_negative(v) -> str | None:
    return None if v >= 0 and math.isfinite(v) else "a finite number ≥ 0"


def _tolerance(v) -> str | None:
    return None if 1e-14 <= v < 1 else "a number in [1e-14, 1)"


def _open_unit(v) -> str | None:
    return None if 0 < v < 1 else "a number in (0, 1)"


def _above_one(v) -> str | None:
    return None if v > 1 and math.isfinite(v) else "a finite number > 1 (Lemma 2.2)"


def _count(v) -> str | None:
    return None if isinstance(v, int) and v >= 1 else "a whole number ≥ 1"


def _seed(v) -> str | None:
    ok = isinstance(v, int) and 0 <= v <= 2**63 - 1
    return None if ok else "a whole number in [0, 2**63 − 1] (an HDF5 int64 attribute)"


def _unit_sign(v) -> str | None:
    return None if v in (1, -1) else "+1 or −1"


def _sign_choice(v) -> str | None:
    return None if v in ("derived", "printed") else "'derived' or 'printed'"


def _nussbaum_choice(v) -> str | None:
    choices = ("zeta2_cos", "zeta2_sin", "exp_zeta2_cos")
    return None if v in choices else " or ".join(repr(c) for c in choices)


def _rbf_net(net) -> str | None:
    """An RBF net (3.3): ``neurons`` ≥ 1, ``width`` σ > 0, one centre width per input."""
    if not isinstance(net, DictConfig):
        return "a mapping {neurons, centres, width, inputs}"
    neurons, width = net.get("neurons"), net.get("width")
    centres, inputs = net.get("centres"), net.get("inputs")
    if not (isinstance(neurons, int) and not isinstance(neurons, bool) and neurons >= 1):
        return "neurons: a whole number ≥ 1"
    if not (_is_number(width) and width > 0 and math.isfinite(width)):
        return "width: a finite number > 0"
    if not isinstance(centres, ListConfig) or not len(centres):
        return "centres: a non-empty list of numbers (the w of c_j = (2j − l)/l · w)"
    if not all(_is_number(x) and math.isfinite(x) for x in centres):
        return "centres: a list of finite numbers"
    if isinstance(inputs, ListConfig) and len(inputs) != len(centres):
        return f"one centre width per input ({len(inputs)} inputs, {len(centres)} widths)"
    return None


def _backlash(actuator) -> str | None:
    """Backlash-like hysteresis (4.3) needs c > B1 (§4.2.2)."""
    if not isinstance(actuator, DictConfig) or actuator.get("name") != "backlash":
        return None
    c, b1 = actuator.get("c"), actuator.get("B1")
    if _is_number(c) and _is_number(b1) and not c > b1:
        return "c > B1 for backlash-like hysteresis (§4.2.2)"
    return None


def _choice(*options: str) -> Callable:
    def rule(v) -> str | None:
        return None if v in options else " or ".join(repr(o) for o in options)

    return rule


def _q_diag(v) -> str | None:
    ok = isinstance(v, ListConfig) and len(v) >= 1 and all(_is_number(x) and x > 0 for x in v)
    return None if ok else "a list of numbers > 0 (the diagonal of Q > 0)"


def _gain_pair(v) -> str | None:
    ok = isinstance(v, ListConfig) and len(v) == 2 and all(_is_number(x) and x > 0 for x in v)
    return None if ok else "a list of 2 numbers > 0 (n = 2)"


def _null_or_positive(v) -> str | None:
    ok = _is_number(v) and v > 0 and math.isfinite(v)
    return None if ok else "null or a finite number > 0"


def _null_or_non_negative(v) -> str | None:
    ok = _is_number(v) and v >= 0 and math.isfinite(v)
    return None if ok else "null or a finite number ≥ 0"


def _names(v) -> str | None:
    ok = isinstance(v, ListConfig) and len(v) >= 1 and all(isinstance(x, str) for x in v)
    return None if ok else "null or a non-empty list of state and signal names"


def _save_iterations(cfg: DictConfig) -> str | None:
    """``save_iterations``: null, or iteration numbers k in 1..iterations, or −1 (the last)."""
    ks, n = cfg.get("save_iterations"), cfg.get("iterations")
    if ks is None or not isinstance(n, int):
        return None
    want = f"null or a non-empty list of iterations k in 1..{n}, or −1 for the last"
    if not isinstance(ks, ListConfig) or not len(ks):
        return want
    ok = all(isinstance(k, int) and not isinstance(k, bool) and (k == -1 or 1 <= k <= n)
             for k in ks)  # fmt: skip
    return None if ok else want


RULES: dict[str, Callable] = {
    "seed": _seed,
    "iterations": _count,
    "T": _positive,
    "dt": _positive,
    "diverge_bound": _positive,
    "solver": _choice("rk4", "trbdf2"),  # ailc_cli.engine.loop.RK4, TRBDF2
    "rtol": _tolerance,
    "atol": _positive,
    "save": _choice("full", "metrics"),
    "save_every": _count,
    "save_signals": _names,  # names the loop has: traces.save_plan, through experiment.check_room
    "lam": _positive,
    "K": _positive,
    "K1": _positive,
    "b": _above_one,
    "q": _non_negative,
    "epsilon_1": _positive,
    "epsilon_2": _positive,
    "h1": _non_negative,
    "h2": _non_negative,
    "Gamma": _positive,
    "sigma": _non_negative,
    "gamma": _open_unit,
    "sign": _sign_choice,
    "plant.g_sign": _unit_sign,
    "actuator.m0": _positive,
    "actuator.b_r": _non_negative,
    # chapters 3 and 4
    "q1": _non_negative,  # 0 switches the law off (an ablation); the book learns with > 0
    "q2": _non_negative,
    "q3": _non_negative,
    "k1": _positive,
    "sigma_1": _non_negative,
    "sigma_2": _non_negative,
    "sigma_W": _non_negative,
    "g_sign": _unit_sign,
    "nussbaum": _nussbaum_choice,
    "nn.xi": _rbf_net,
    "nn.psi": _rbf_net,
    "nn.phi": _rbf_net,
    "actuator": _backlash,
    "actuator.alpha": _non_negative,
    "actuator.c": _positive,
    # chapter 5, §5.3
    "u_M": _positive,
    "eta_min": _null_or_non_negative,  # null in chapters 2, 3, 4, 6: the solver's floor
    "gamma1": _open_unit,
    "gamma2": _open_unit,
    "delta": _positive,
    "tau_f": _positive,
    "alpha_q": _non_negative,
    "alpha_p": _non_negative,
    "Gamma_W": _positive,
    "delta_W": _non_negative,
    "driver": _choice("book", "exact"),
    "observer.gain": _choice("book", "lmi"),
    "observer.input": _choice("v", "u"),
    "observer.Q": _q_diag,
    # chapter 5, §5.4
    "K_c": _gain_pair,
    "observer.K_o": _gain_pair,
    "K_a": _positive,
    "alpha0": _positive,
    "Delta_q": _positive,
    "Delta_p": _non_negative,
    "w0": _choice("ea0", "zero"),
    "zhat0": _choice("zero", "measured"),
    "r_form": _choice("printed", "needed"),
    "qfilter.cutoff": _null_or_positive,
    "qfilter.order": _count,
    "nn.phi_f": _rbf_net,
    "nn.phi_h": _rbf_net,
    # chapter 6
    "delta1": _positive,
    "gamma3": _open_unit,
    "inverse": _choice("transpose", "printed"),
    "g_estimate": _choice("learned", "nominal"),
    "estimates": _choice("nn", "true_model"),
    "plant.history": _choice("initial", "zero"),
    "observer.m1": _positive,
    "observer.D2": _non_negative,
    "nn.f": _rbf_net,
    "nn.g": _rbf_net,
}


def check_values(cfg: DictConfig) -> None:
    """The range rules, and the rules that tie keys together."""
    check_direction(cfg)
    cfg = law_view(cfg)  # keys a law ranges differently (Chien's γ, high-order b) are checked there
    for path, rule in RULES.items():
        value = OmegaConf.select(cfg, path)
        if value is None:
            continue
        problem = rule(value)
        if problem:
            raise ConfigError(f"{path}: expected {problem}, got {value!r}")
    plant = cfg.get("plant")
    if isinstance(plant, DictConfig) and plant.get("name") == "scalar" and "module" not in plant:
        from ailc_cli.components.plant import (
            XI,  # the book's (1.14): a module's own `xi` means its own
        )

        problem = _choice(*XI)(plant.xi)
        if problem:
            raise ConfigError(f"plant.xi: expected {problem}, got {plant.xi!r}")
    if cfg.actuator.get("b_l") is not None and cfg.actuator.b_l > 0:
        raise ConfigError(f"actuator.b_l: expected a number ≤ 0 (2.3), got {cfg.actuator.b_l!r}")
    if cfg.get("epsilon") is not None:
        if not _is_number(cfg.epsilon) or cfg.epsilon <= 0:
            raise ConfigError(f"epsilon: expected null or a number > 0, got {cfg.epsilon!r}")
    steps = cfg.T / cfg.dt
    if cfg.dt > cfg.T or abs(steps - round(steps)) > 1e-6 * max(1.0, steps):
        raise ConfigError(f"dt: expected a step that divides T = {cfg.T}, got {cfg.dt!r}")
    cutoff = OmegaConf.select(cfg, "qfilter.cutoff")
    if _is_number(cutoff) and cutoff * cfg.dt >= math.pi:  # a digital filter needs Wn < 1
        raise ConfigError(f"qfilter.cutoff: expected a cutoff below the Nyquist frequency "
                          f"π/dt = {math.pi / cfg.dt:.6g} rad/s, got {cutoff!r}")  # fmt: skip
    n = len(cfg.x0_interval)
    for i, pair in enumerate(cfg.x0_interval):
        if len(pair) != 2 or pair[0] > pair[1]:
            raise ConfigError(f"x0_interval: entry {i} must be [low, high], got {_show(pair)}")
    if cfg.x0 is not None:
        if not isinstance(cfg.x0, ListConfig) or not all(_is_number(x) for x in cfg.x0):
            raise ConfigError(f"x0: expected null or a list of {n} numbers, got {_show(cfg.x0)}")
        if len(cfg.x0) != n:
            raise ConfigError(f"x0: expected {n} numbers (one per state), got {len(cfg.x0)}")
    rand = cfg.rand
    if not (rand == "uniform" or (_is_number(rand) and math.isfinite(rand))):
        raise ConfigError(f"rand: expected 'uniform' or a number, got {rand!r}")
    problem = _save_iterations(cfg)
    if problem:
        raise ConfigError(f"save_iterations: expected {problem}, got {_show(cfg.save_iterations)}")


def _plant_sign(cfg: DictConfig) -> float | None:
    """The sign of the plant's control gain g, as the config sets it: the product of the
    experiment's ``g_sign``, the plant's own ``g_sign`` and the sign of its ``g``, those that
    are set (:func:`ailc_cli.components.plant.second_order_plant` multiplies them); None if none
    is."""
    g = OmegaConf.select(cfg, "plant.g")
    factors = [cfg.get("g_sign"), OmegaConf.select(cfg, "plant.g_sign"),
               None if not _is_number(g) or g == 0 else (1.0 if g > 0 else -1.0)]  # fmt: skip
    set_ = [float(f) for f in factors if f is not None and _is_number(f)]
    return math.prod(set_) if set_ else None


def check_direction(cfg: DictConfig) -> None:
    """A classical law (its ``direction`` key) needs the known sign of the plant's control gain:
    ``direction`` must have the sign the config gives g (:func:`_plant_sign`)."""
    sign, direction = _plant_sign(cfg), cfg.get("direction")
    if sign is not None and _is_number(direction) and direction * sign <= 0:
        raise ConfigError(f"direction: law {cfg.get('law')} needs the known sign of the plant's "
                          f"control gain: direction = {direction!r} but the gain has sign "
                          f"{sign:+g} (set direction={sign:g})")  # fmt: skip


def law_view(cfg: DictConfig) -> DictConfig:
    """``cfg`` without the keys a law ranges differently from the chapters, after checking them
    the law's way: Chien's γ ∈ [0, 1] (1.20) (the chapters' mixed laws need 0 < γ < 1), and the
    high-order coefficient list ``b`` of (1.4) (chapter 2's ``b`` is a number > 1)."""
    law, drop = cfg.get("law"), []
    if law == "chien" and "gamma" in cfg:
        if not (_is_number(cfg.gamma) and 0 <= cfg.gamma <= 1):
            raise ConfigError(f"gamma: expected a number in [0, 1] (1.20), got {cfg.gamma!r}")
        drop.append("gamma")
    if law == "high_order":
        for key in ("a", "b"):
            v = cfg.get(key)
            ok = isinstance(v, ListConfig) and len(v) >= 1
            if not ok or not all(_is_number(x) and math.isfinite(x) for x in v):
                want = "a non-empty list of numbers (1.4)"
                raise ConfigError(f"{key}: expected {want}, got {_show(v)}")
        drop.append("b")
    if not drop:
        return cfg
    return OmegaConf.masked_copy(cfg, [k for k in cfg if k not in drop])


def _forgetting(v) -> str | None:
    return None if _is_number(v) and 0 < v <= 1 else "a number in (0, 1] (1.6)"


RULES.update({
    "kp": _non_negative,
    "kd": _non_negative,
    "ki": _non_negative,
    "p": _forgetting,
    "tau_d": _positive,
    "direction": _unit_sign,
    "error": _choice("output", "filtered"),
})  # fmt: skip


def _is_finite(v) -> bool:
    """A number that is a finite float (an integer too large for a float is not)."""
    try:
        return _is_number(v) and math.isfinite(float(v))
    except OverflowError:
        return False


def _show_number(v) -> str:
    if isinstance(v, int) and not _is_finite(v):
        return f"an integer of {len(str(abs(v)))} digits (too large for a float)"
    return repr(v)


def check_finite(node: DictConfig | ListConfig, prefix: str = "") -> None:
    """Every number of ``node`` outside ``hydra``, list elements included, is finite; every
    interpolation resolves."""
    listed = isinstance(node, ListConfig)
    for key in range(len(node)) if listed else list(node.keys()):
        path = f"{prefix}[{key}]" if listed else f"{prefix}.{key}" if prefix else str(key)
        if path == "hydra":
            continue
        try:
            value = node[key]
        except OmegaConfBaseException as exc:
            raw = OmegaConf.to_container(node, resolve=False)[key]
            reason = str(exc).splitlines()[0]
            raise ConfigError(f"{path}: cannot resolve {raw!r} ({reason})") from None
        if isinstance(value, DictConfig | ListConfig):
            check_finite(value, path)
        elif _is_number(value) and not _is_finite(value):
            raise ConfigError(f"{path}: expected a finite number, got {_show_number(value)}")


# Lists the code indexes by position: they keep the length of their default.
FIXED_LENGTH = {
    "x0_interval": "one [low, high] per state",
    "observer.Q": "the diagonal of Q, one entry per observer state",
    "K_c": "n = 2",
    "observer.K_o": "n = 2",
}
REFERENCE_LISTS = ("amplitude", "omega", "phase", "channel")


def check_lengths(cfg: DictConfig, defaults: DictConfig) -> None:
    """The lists of :data:`FIXED_LENGTH` keep their default's length; the reference's lists
    have one entry per term of y_d; ``reference.channel`` names only the default's outputs."""
    for path, why in FIXED_LENGTH.items():
        value, default = OmegaConf.select(cfg, path), OmegaConf.select(defaults, path)
        if isinstance(value, ListConfig) and isinstance(default, ListConfig):
            if len(value) != len(default):
                raise ConfigError(f"{path}: expected {len(default)} entries ({why}), "
                                  f"got {len(value)}")  # fmt: skip
    ref, ref0 = cfg.get("reference"), defaults.get("reference")
    if not isinstance(ref, DictConfig) or not isinstance(ref0, DictConfig):
        return
    lengths = {k: len(ref[k]) for k in REFERENCE_LISTS if isinstance(ref.get(k), ListConfig)}
    n = lengths.get("amplitude")
    if n == 0:
        raise ConfigError("reference.amplitude: expected at least one term of y_d, got []")
    bad = [k for k, m in lengths.items() if m != n]
    if n is not None and bad:
        if n != len(ref0.amplitude) and all(lengths[k] == len(ref0[k]) for k in bad):
            key, want, got, like = "amplitude", lengths[bad[0]], n, bad  # amplitude was changed
        else:
            key, want, got, like = bad[0], n, lengths[bad[0]], ["amplitude"]
        others = ", ".join(f"reference.{k}" for k in like)
        raise ConfigError(f"reference.{key}: expected {want} entries (one per term of y_d, "
                          f"as {others}), got {got}")  # fmt: skip
    channel, channel0 = ref.get("channel"), ref0.get("channel")
    if isinstance(channel, ListConfig) and isinstance(channel0, ListConfig):
        outputs = sorted(set(channel0))
        if not set(channel) <= set(outputs):
            raise ConfigError(f"reference.channel: expected entries in {outputs} (the plant's "
                              f"outputs), got {_show(channel)}")  # fmt: skip


def _nn_delay(i: int) -> tuple[list[str], str, Callable]:
    keys = [f"plant.tau{i}.{k}" for k in ("c", "sin", "cos", "omega")]
    return keys, f"τ{i}(t) = c + sin·sin(ωt) + cos·cos(ωt)", lambda c, s, k, w: (c, s, k, w)


# The time delays of each plant: (their keys, τ(t) as plant.py computes it, and the coefficients
# (offset, a, b, ω) of τ(t) = offset + a sin ωt + b cos ωt from the keys' values).
DELAYS: dict[str, list[tuple[list[str], str, Callable]]] = {
    "chapter2": [(["plant.tau_amp"], "τ(t) = tau_amp (1 + sin t)",
                  lambda a: (a, a, 0.0, 1.0))],
    "chapter3": [_nn_delay(1), _nn_delay(2)],
    "chapter4": [_nn_delay(1), _nn_delay(2)],
    "chapter5": [([f"plant.tau{i}_amp", f"plant.tau{i}_omega"], f"τ{i}(t) = amp (1 + sin ωt)",
                  lambda a, w: (a, a, 0.0, w)) for i in (1, 2)],
    "manipulator": [([f"plant.tau{i}.amp", f"plant.tau{i}.sign", f"plant.tau{i}.omega"],
                  f"τ{i}(t) = amp (1 + sign sin ωt)", lambda a, s, w: (a, a * s, 0.0, w))
                 for i in (1, 2)],
}  # fmt: skip


def check_delays(cfg: DictConfig, defaults: DictConfig) -> None:
    """Every delay τ(t) ≥ 0 for all t (a negative delay reads the future): the minimum of
    offset + a sin ωt + b cos ωt is offset − √(a² + b²) (offset + b for ω = 0). The key named
    is the first of the delay's keys that differs from its default."""
    plant = OmegaConf.select(cfg, "plant.name") or cfg.get("scheme")
    for keys, formula, form in DELAYS.get(plant, []):
        values = [OmegaConf.select(cfg, k) for k in keys]
        if not all(_is_number(v) for v in values):
            continue
        offset, a, b, omega = form(*values)
        low = offset + b if omega == 0 else offset - math.hypot(a, b)
        if low < 0:
            changed = [k for k, v in zip(keys, values, strict=True)
                       if v != OmegaConf.select(defaults, k)]  # fmt: skip
            given = ", ".join(
                f"{k.rsplit('.', 1)[-1]} = {v:g}" for k, v in zip(keys, values, strict=True)
            )
            raise ConfigError(f"{(changed or keys)[0]}: a delay must be ≥ 0 for all t, but "
                              f"{formula} reaches {low:.4g} with {given}")  # fmt: skip


def _manipulator(cfg: DictConfig):
    """Chapter 6's arm as its controller will build it (:func:`ailc_cli.components.manipulator.
    manipulator_plant`), or None where :func:`check_components` will refuse the plant (another
    controller's, or a module that does not offer (6.1)); what the module's ``make`` raises is
    a ConfigError naming ``plant.module``."""
    node = cfg.get("plant")
    if cfg.get("scheme") != "chapter6" or not isinstance(node, DictConfig):
        return None
    from ailc_cli.components.manipulator import MANIPULATORS, manipulator_plant  # chapter 6's only

    module = node.get("module")
    if module is None:
        return manipulator_plant(cfg) if node.get("name") in MANIPULATORS else None
    check_module(cfg, "chapter6", "plant")
    try:
        return manipulator_plant(cfg)
    except Exception as exc:  # noqa: BLE001 - a module of one's own: any error is its
        reason = (str(exc).splitlines() or [""])[0]
        raise ConfigError(f"plant.module={module}: make(node, g_sign) failed: "
                          f"{type(exc).__name__}: {reason}") from None  # fmt: skip


def check_inertia(cfg: DictConfig, defaults: DictConfig) -> None:
    """Chapter 6's arm has a positive definite M(q): m1 > 0 in m1 I ≤ M(q) (6.2), which the
    observer's LMI (6.10) and the controller's nominal Ĝ = M(0)^{−1} need. The key named is the
    first of the plant's numbers that differs from its default."""
    plant = _manipulator(cfg)
    if plant is None:
        return
    m1 = plant.inertia_bounds(plant.params)[0]
    if not m1 > 0:
        node, base = cfg.plant, OmegaConf.select(defaults, "plant")
        changed = [f"plant.{k}" for k, v in node.items() if isinstance(base, DictConfig)
                   and _is_number(v) and v != base.get(k)]  # fmt: skip
        raise ConfigError(f"{(changed or ['plant'])[0]}: M(q) of (6.1) is not positive definite "
                          f"for these parameters (m1 of (6.2) = {m1:.4g})")  # fmt: skip


def check_observer(cfg: DictConfig) -> None:
    """With ``observer.gain=lmi``, the LMI that the observer's gains come from must have a
    solution: (5.11) of the state observer, (6.10) of the manipulator's
    (:mod:`ailc_cli.components.observer`)."""
    ob = cfg.get("observer")
    if not isinstance(ob, DictConfig) or ob.get("gain") != "lmi":
        return
    chapter = 6 if ob.get("name") == "manipulator" else 5
    m1, D2 = 1.0, 0.0
    if chapter == 6:
        m1, D2 = ob.m1, ob.D2
        if m1 is None:
            plant = _manipulator(cfg)
            if plant is None:  # the components' check refuses this plant
                return
            m1 = plant.inertia_bounds(plant.params)[0]  # > 0: check_inertia
    lam = None if ob.lam is None else float(ob.lam)
    reason = _lmi_problem(chapter, tuple(float(q) for q in ob.Q), lam, float(cfg.delta),
                          float(m1), float(D2))  # fmt: skip
    if reason:
        eq = "(6.10)" if chapter == 6 else "(5.11)"
        raise ConfigError(f"observer.gain: lmi: the LMI {eq} has no solution for observer.Q = "
                          f"{_show(ob.Q)}, observer.lam = {ob.lam}, delta = {cfg.delta} "
                          f"({reason}); use observer.gain=book or change them")  # fmt: skip


@lru_cache(maxsize=64)
def _lmi_problem(chapter: int, Q: tuple[float, ...], lam: float | None, delta: float,
                 m1: float, D2: float) -> str | None:  # fmt: skip
    """Why the observer LMI has no solution, or None (cached: a sweep asks once per request)."""
    import numpy as np

    from ailc_cli.components import lmi

    try:
        lmi.solve(np.diag(Q), chapter=chapter, lam=lam, delta=delta, m1=m1, D2=D2)
    except lmi.LMIInfeasible as exc:
        return str(exc)
    return None


COMPONENT_GROUPS = ("plant", "actuator", "observer", "law")


def controller(scheme: str):
    """The module of controller ``scheme`` (``ailc_cli/schemes/<scheme>.py``)."""
    import importlib

    return importlib.import_module(f"ailc_cli.schemes.{scheme}")


def accepts(scheme: str) -> dict[str, tuple[tuple[str, ...], str]]:
    """The ``ACCEPTS`` of controller ``scheme``: per component group, (the options its loop
    reads, what it needs)."""
    return getattr(controller(scheme), "ACCEPTS", {})


# The key that names a component's module of one's own, by group.
MODULE_KEYS = {"plant": "plant.module", "law": "law_module", "actuator": "actuator.module"}


def check_module(cfg: DictConfig, scheme: str, group: str) -> None:
    """A plant (``plant.module``), a weight law (``law_module``) or an actuator
    (``actuator.module``) of one's own: importable, with the contract of
    :mod:`ailc_cli.components.plant`,
    :mod:`ailc_cli.components.law` or :mod:`ailc_cli.components.actuator`, and of the form the
    controller needs (its
    ``PLANT_FORM``, ``LAW_FORM`` or ``ACTUATOR_FORM``)."""
    from ailc_cli.components.actuator import actuator_module
    from ailc_cli.components.extension import load as load_module
    from ailc_cli.components.law import law_module
    from ailc_cli.components.plant import plant_module

    load, form = {"plant": (plant_module, "PLANT_FORM"), "law": (law_module, "LAW_FORM"),
                  "actuator": (actuator_module, "ACTUATOR_FORM")}[group]  # fmt: skip
    key = MODULE_KEYS[group]
    name = OmegaConf.select(cfg, key)
    text = f"{key}={name}"
    needs = getattr(controller(scheme), form, None)
    if needs is None:
        raise ConfigError(f"{text}: {scheme}'s controller takes only its own {group}s "
                          f"({accepts(scheme)[group][1]})")  # fmt: skip
    try:  # the form first: what the controller needs decides which functions must be there
        form_of = load_module(str(name), ("FORM",), f"ailc_cli.{group}").FORM
        if form_of == needs:
            load(str(name))
    except ValueError as exc:
        raise ConfigError(f"{text}: {exc}") from None
    if form_of != needs:
        article = "an" if group[0] in "aeiou" else "a"
        raise ConfigError(f"{text}: the module offers {article} {group} of the form {form_of}; "
                          f"{scheme}'s controller needs {needs}")  # fmt: skip
    if group == "plant" and cfg.get("estimates") == "true_model":  # chapter 6's wiring check
        missing = [f for f in ("f_true", "g_true") if not hasattr(load(str(name)), f)]
        if missing:
            raise ConfigError(f"estimates=true_model: {text} defines no {' or '.join(missing)} "
                              "(the true f and M^{-1} of (6.4) that it uses)")  # fmt: skip
    if group == "actuator":  # its memory, as the loop will index it
        from ailc_cli.components.actuator import black_box_actuator

        try:
            black_box_actuator(cfg.actuator)
        except ValueError as exc:
            raise ConfigError(f"{text}: {exc}") from None


def check_components(cfg: DictConfig, choices: DictConfig) -> None:
    """Refuse a component that the controller of ``cfg.scheme`` is not written for, so that a
    run never records one it did not simulate: its module's ``ACCEPTS`` maps a group to (the
    options its loop reads, what it needs). Checked are the option chosen (``choices``:
    Hydra's ``hydra.runtime.choices``) and the ``name`` the group's node carries (a value
    override may set it); a component group the controller does not declare is refused. A
    plant or an actuator whose node names a ``module`` of one's own, or a law with a
    ``law_module``, is checked by what that module offers (:func:`check_module`) instead of by
    its option. A
    controller that its law brings (``CHOSEN_BY_LAW``: the law's YAML sets ``scheme``) has
    the law named in what it refuses: that is the choice that set it."""
    scheme = cfg.get("scheme")
    declared = accepts(scheme)
    by_law = getattr(controller(scheme), "CHOSEN_BY_LAW", False)
    groups = ("law", *(g for g in COMPONENT_GROUPS if g != "law")) if by_law else COMPONENT_GROUPS
    for group, key in MODULE_KEYS.items():
        if OmegaConf.select(cfg, key) is not None:
            check_module(cfg, scheme, group)
            groups = tuple(g for g in groups if g != group)
            node, choice = cfg.get(group), choices.get(group)
            if isinstance(node, DictConfig) and choice is not None and node.get("name") != choice:
                raise ConfigError(f"{group}.name={node.get('name')}: {group}={choice} runs the "
                                  f"module {OmegaConf.select(cfg, key)}; choose another "
                                  f"{group} with {group}=...")  # fmt: skip
    for group in groups:
        node = cfg.get(group)
        named = node.get("name") if isinstance(node, DictConfig) else node
        given = [(f"{group}={choices.get(group)}", choices.get(group)),
                 (f"{group}.name={named}", named)]  # fmt: skip
        for text, option in given:
            if option is None:
                continue
            if group not in declared:
                raise ConfigError(f"{text}: {scheme}'s controller has no {group} to choose")
            options, needs = declared[group]
            if option in options:
                continue
            if by_law and group != "law":
                raise ConfigError(f"law={cfg.get('law')}: its controller ({scheme}) needs "
                                  f"{needs}, not {text}")  # fmt: skip
            raise ConfigError(f"{text}: {scheme}'s controller needs {needs}")


def validate(cfg: DictConfig, defaults: DictConfig) -> None:
    """Raise :class:`ConfigError` unless ``cfg`` is fit to run (``defaults``: the experiment
    composed with the same group choices, the schema)."""
    if cfg.get("scheme") != defaults.get("scheme"):  # the controller is the experiment's own
        raise ConfigError(f"scheme: set by the experiment and its law ({defaults.get('scheme')!r}"
                          f"), got {cfg.get('scheme')!r}")  # fmt: skip
    check_finite(cfg)
    check_types(cfg, defaults)
    check_lengths(cfg, defaults)
    check_values(cfg)
    check_delays(cfg, defaults)
    check_inertia(cfg, defaults)
    check_observer(cfg)


def experiments() -> dict[str, list[str]]:
    """Experiment configs and their book experiment numbers."""
    found = {}
    for path in sorted(CONF_DIR.glob("*.yaml")):
        exp_dir = CONF_DIR / path.stem / "exp"
        found[path.stem] = sorted(p.stem for p in exp_dir.glob("*.yaml"))
    return found
