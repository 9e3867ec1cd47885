"""Figures of a run folder, as the book's captions describe them (``ailc plot RUN``).

A figure is described by a :class:`FigureSpec`: what it shows (an iteration's signals against
t, a metric against k, or a signal over the joined iterations) and the book's number. Files
are PNG and PDF with fixed metadata, so the same traces give the same files.
"""

from __future__ import annotations

import functools
import io
import os
import textwrap
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from ailc_cli.records.tables import BadFile, read_rows, write_atomic  # noqa: E402
from ailc_cli.records.traces import read_traces, run_record  # noqa: E402

plt.rcParams.update({"figure.figsize": (5.0, 3.2), "font.size": 9, "axes.grid": True,
                     "grid.alpha": 0.3, "savefig.dpi": 150, "svg.hashsalt": "ailc"})  # fmt: skip

# Plain-text labels with units for the signals the figures show.
LABELS = {
    "x1": "$y_k = x_{1,k}$", "y_d": "$y_d$", "xh1": r"$\hat{x}_{1,k}$", "v": "$v_k$",
    "u": "$u_k$", "zeta": r"$\zeta$", "N_zeta": r"$N(\zeta)$", "s": "$s_k$", "e1": "$e_{1,k}$",
    "int_s2": r"$\int_0^T s_k^2\,dt$", "int_z1_sq": r"$\int_0^T z_{1,k}^2\,dt$",
    "int_e1_sq": r"$\int_0^T e_{1,k}^2\,dt$",
    "int_e_q1_sq": r"$\int_0^T (q_{1,k}-q_{1d})^2\,dt$",
    "int_e_q2_sq": r"$\int_0^T (q_{2,k}-q_{2d})^2\,dt$",
    "q_1": "$q_{1,k}$ (rad)", "q_2": "$q_{2,k}$ (rad)", "yd_1": "$q_{1d}$ (rad)",
    "yd_2": "$q_{2d}$ (rad)",
}  # fmt: skip


@dataclass
class FigureSpec:
    """``kind``: ``signals`` (``names`` against t at iteration ``k``: "first" or "last"),
    ``metric`` (metric columns ``names`` against k), ``joined`` (``names`` over all
    iterations laid end to end)."""

    number: str
    kind: str
    names: list[str]
    caption: str
    k: str = "last"
    log: bool = False
    runs: dict[str, Path] = field(default_factory=dict)  # label -> run folder, for comparisons


class Run:
    """The summary and traces of one run folder (:class:`BadFile` if the summary is
    unreadable, and if the traces are when they are first asked for: the metrics, which the
    tables and claims read, need no trace file)."""

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.rows = read_rows(self.folder / "summary.csv", numbers=True)

    @property
    def has_traces(self) -> bool:
        """False for a run saved with ``save=metrics`` (its summary only)."""
        return (self.folder / "traces.h5").exists() or run_record(self.folder).get(
            "save") != "metrics"  # fmt: skip

    @cached_property
    def _index(self) -> tuple[str, list[str], set[str]]:
        path = self.folder / "traces.h5"
        if not self.has_traces:
            raise BadFile(f"{self.folder}: saved with save=metrics: no traces (its metrics are "
                          "in summary.csv)")  # fmt: skip
        return read_traces(path)

    @property
    def status(self) -> str:
        return self._index[0]

    @property
    def keys(self) -> list[str]:
        """The saved iterations (``k001``, ...)."""
        return self._index[1]

    @property
    def names(self) -> set[str]:
        """The saved states and signals."""
        return self._index[2]

    def has(self, name: str) -> bool:
        """A metric column, or a saved state or signal."""
        return name in self.rows[0] or name in self.names

    def iteration(self, which: str) -> str:
        return self.keys[0] if which == "first" else self.keys[-1]

    def trace(self, key: str, name: str) -> tuple[np.ndarray, np.ndarray]:
        with h5py.File(self.folder / "traces.h5", "r") as f:
            return f[f"iterations/{key}/t"][:], f[f"iterations/{key}/{name}"][:]

    def metric(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        k = np.array([float(r["k"]) for r in self.rows])
        return k, np.array([float(r[name]) for r in self.rows])


def _label(name: str) -> str:
    return LABELS.get(name, name)


@functools.cache
def _figure() -> tuple[Figure, plt.Axes]:
    """The one figure of this process, with its one axes, that :func:`draw` and
    :func:`band_figure` draw into, in the frame every figure here has (fixed margins instead of
    a layout engine: the constrained layout measured every tick label and tripled the time of a
    savefig). A new figure and axes for each drawing cost a fifth of the drawing."""
    fig = Figure()
    fig.subplots_adjust(left=0.14, right=0.97, bottom=0.14, top=0.84)
    return fig, fig.add_subplot()


os.register_at_fork(after_in_child=_figure.cache_clear)  # as matplotlib's font cache: a forked
# worker draws into a figure of its own


def _axes() -> tuple[Figure, plt.Axes]:
    """:func:`_figure`, its axes cleared (``Axes.clear``: scales, locators, formatters, limits,
    title and legend as a new axes has them)."""
    fig, ax = _figure()
    ax.clear()
    return fig, ax


def draw(spec: FigureSpec, run: Run | None, title: str) -> Figure:
    """The figure of ``spec`` from ``run`` (or from ``spec.runs``, one line each), valid until
    the next one is drawn."""
    fig, ax = _axes()
    runs = {label: Run(p) for label, p in spec.runs.items()} or {"": run}
    for label, r in runs.items():
        prefix = f"{label}: " if label else ""
        if spec.kind == "signals":
            key = r.iteration(spec.k)
            for name in spec.names:
                t, values = r.trace(key, name)
                ax.plot(t, values, lw=1.0, label=prefix + _label(name))
            ax.set_xlabel("t (s)")
        elif spec.kind == "metric":
            for name in spec.names:
                k, values = r.metric(name)
                ax.plot(k, values, "o-", ms=3, lw=1.0, label=prefix + _label(name))
            ax.set_xlabel("iteration k")
            ax.xaxis.get_major_locator().set_params(integer=True)
        elif spec.kind == "joined":
            offset = 0.0
            for name in spec.names:
                ts, vs = [], []
                offset = 0.0
                for key in r.keys:
                    t, values = r.trace(key, name)
                    ts.append(t + offset)
                    vs.append(values)
                    offset += t[-1] if t.size else 0.0  # an iteration diverged at t = 0
                ax.plot(np.concatenate(ts), np.concatenate(vs), lw=1.0, label=prefix + _label(name))
            ax.set_xlabel("t over the joined iterations (s)")
        else:
            raise ValueError(f"unknown figure kind {spec.kind!r}")
    if spec.log:
        ax.set_yscale("log")
    ax.legend(fontsize=7)
    ax.set_title("\n".join(textwrap.wrap(title, 90)), fontsize=7, **_title_place(ax))
    return fig


def _title_place(ax: plt.Axes) -> dict:
    """``y=1.0`` where the y axis will show no offset text (``1e3``, ``+1``): the place that
    matplotlib's automatic one finds there (the x axis has its ticks and label at the bottom),
    without laying out every y tick label at each savefig to look for that text; {} (the
    automatic place) otherwise. The tick positions, and so the offset, do not depend on the
    dpi: one look serves the PNG and the PDF. Call it once everything is plotted."""
    formatter = ax.yaxis.get_major_formatter()
    formatter.set_locs(ax.yaxis.get_majorticklocs())
    return {} if formatter.get_offset() else {"y": 1.0}


def band_figure(x: list, stats: dict[str, np.ndarray], xlabel: str, metric: str,
                title: str) -> Figure:  # fmt: skip
    """``stats["mean"]`` against ``x`` with the min-max band and the ±std band (a sweep's
    statistics per value of a key). An axis is logarithmic where its positive values span
    more than two decades; there the std band's lower edge is the minimum where mean - std
    would be negative. Text values of ``x`` are categories, in order; for them (and a
    single value) the bands are bars. Valid until the next figure is drawn."""
    fig, ax = _axes()
    numeric = all(isinstance(v, int | float) for v in x)
    pos = np.asarray(x, dtype=float) if numeric else np.arange(len(x), dtype=float)
    mean, std, low, high = (np.asarray(stats[s], float) for s in ("mean", "std", "min", "max"))
    log_y = _spans_decades(np.concatenate([low, high]))
    lower = mean - std
    if log_y:
        lower = np.where(lower > 0, lower, low)
    if numeric and len(x) > 1:
        ax.fill_between(pos, low, high, color="C0", alpha=0.15, lw=0, label="min-max")
        ax.fill_between(pos, lower, mean + std, color="C0", alpha=0.35, lw=0, label="±1 std")
        if _spans_decades(pos):
            ax.set_xscale("log")
    else:  # categories or a single value: the bands as bars
        ax.vlines(pos, low, high, color="C0", alpha=0.15, lw=8, label="min-max")
        ax.vlines(pos, lower, mean + std, color="C0", alpha=0.35, lw=8, label="±1 std")
    if not numeric:
        ax.set_xticks(pos, [str(v) for v in x])
        ax.set_xlim(-0.5, len(x) - 0.5)
    ax.plot(pos, mean, "o-" if numeric else "o", color="C0", ms=3, lw=1.0,
            label=f"mean of {_label(metric)}")  # fmt: skip
    if log_y:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(_label(metric))
    ax.legend(fontsize=7)
    ax.set_title("\n".join(textwrap.wrap(title, 80)), fontsize=7)
    return fig


def _spans_decades(values: np.ndarray, decades: float = 2.0) -> bool:
    """Whether the finite values are all positive and span more than ``decades`` decades."""
    finite = values[np.isfinite(values)]
    return finite.size > 1 and finite.min() > 0 and finite.max() / finite.min() > 10**decades


def save(fig: Figure, stem: Path) -> list[Path]:
    """``stem.pdf`` and ``stem.png`` with fixed metadata (identical files for identical data).
    The figure is drawn once, as the PDF; the PNG is that PDF rasterised by pdfium at
    ``savefig.dpi`` (a second matplotlib draw cost about five times as much: every tick and
    text laid out again), so the two files show the same drawing."""
    stem.parent.mkdir(parents=True, exist_ok=True)
    png, pdf = stem.parent / f"{stem.name}.png", stem.parent / f"{stem.name}.pdf"
    document = io.BytesIO()
    fig.savefig(document, format="pdf",
                metadata={"Creator": None, "Producer": None, "CreationDate": None})  # fmt: skip
    plt.close(fig)
    write_atomic(pdf, document.getvalue())  # a killed run leaves no half-written figure
    write_atomic(png, _rasterised(document.getvalue(), plt.rcParams["savefig.dpi"]))
    return [png, pdf]


def _rasterised(document: bytes, dpi: float) -> bytes:
    """The first page of a PDF as a PNG (RGB on white) at ``dpi``, with no metadata chunks."""
    import pypdfium2

    pdf = pypdfium2.PdfDocument(document)
    try:
        image = pdf[0].render(scale=dpi / 72.0).to_pil()
    finally:
        pdf.close()
    out = io.BytesIO()
    image.save(out, format="png", compress_level=3)  # 3: as small within 7 %, a third faster than 6
    return out.getvalue()


def default_specs(run: Run) -> list[FigureSpec]:
    """What ``ailc plot`` draws for any run: outputs and actuator at the first and last saved
    iteration, every ∫ metric against k, and ζ over the joined saved iterations where there is
    one (of what the run saved: a ``save=metrics`` run, the metrics)."""
    specs = []
    names = run.names if run.has_traces else set()
    outputs = [n for n in ("x1", "xh1", "y_d") if n in names]
    actuator = [n for n in ("v", "u") if n in names]
    for which in ("first", "last"):
        if outputs:
            specs.append(FigureSpec("", "signals", outputs, f"outputs ({which} iteration)", which))
        if actuator:
            specs.append(FigureSpec("", "signals", actuator, f"v and u ({which} iteration)", which))
    for name in (c for c in run.rows[0] if c.startswith("int_")):
        specs.append(FigureSpec("", "metric", [name], f"{name} against k", log=True))
    nussbaum = [n for n in ("zeta", "N_zeta") if n in names]
    if nussbaum:
        specs.append(FigureSpec("", "joined", nussbaum, "Nussbaum gain"))
    return specs


def plot_run(folder: Path, out: Path | None = None) -> list[Path]:
    """Draw :func:`default_specs` of a run folder into ``out`` (default ``folder/figures``)."""
    run = Run(folder)
    out = out or run.folder / "figures"
    files = []
    for i, spec in enumerate(default_specs(run), start=1):
        stem = out / f"fig{i:02d}_{spec.kind}_{'_'.join(spec.names)}_{spec.k}"
        files += save(draw(spec, run, spec.caption), stem)
    return files
