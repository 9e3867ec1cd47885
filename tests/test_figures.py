"""What makes the figures cheaper draws the same files: the title's fixed place
(``figures._title_place``) is where matplotlib's automatic placing puts it, with and without an
offset text on the y axis; the PNG, rasterised from the PDF, is the drawing matplotlib's Agg
makes of the same figure."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from ailc_cli.records import figures
from ailc_cli.records.figures import FigureSpec, draw, save


class FakeRun:
    """What :func:`figures.draw` reads of a run: two iterations of signals and a metric."""

    def __init__(self, offset: float = 0.0):
        self.t = np.linspace(0.0, 10.0, 2001)
        self.offset = offset
        self.keys = ["k001", "k002"]

    def iteration(self, which: str) -> str:
        return self.keys[0] if which == "first" else self.keys[-1]

    def trace(self, key: str, name: str):
        k = self.keys.index(key) + 1
        return self.t, self.offset + np.sin(self.t * (1 + len(name))) / k

    def metric(self, name: str):
        k = np.arange(1.0, 11.0)
        return k, 3.0 * 0.4**k


SPECS = [
    FigureSpec("1.1", "signals", ["x1", "y_d"], "System output y_k versus y_d (k = 1)", "first"),
    FigureSpec("1.2", "signals", ["v", "u"], "The input v_k and output u_k (k = 10)"),
    FigureSpec("1.3", "metric", ["int_s2"], "∫s_k² dt versus the number of iterations", log=True),
    FigureSpec("1.4", "joined", ["zeta"], "The curve of Nussbaum gain ζ"),
]


def _draw_all(folder, run, specs=SPECS * 2) -> dict[str, bytes]:
    for i, spec in enumerate(specs):  # SPECS * 2: the second of each from the caches
        title = f"Fig. {spec.number} — {spec.caption} — §9.9 Experiment {i}"
        save(draw(spec, run, title), folder / f"fig{i}")
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.mark.parametrize("offset", [0.0, 1.0e4])
def test_the_fixed_title_place_is_matplotlibs_automatic_one(tmp_path, offset, monkeypatch):
    run = FakeRun(offset)
    places = []
    place = figures._title_place
    monkeypatch.setattr(figures, "_title_place", lambda ax: places.append(place(ax)) or places[-1])
    fixed = _draw_all(tmp_path / "fixed", run, SPECS)
    monkeypatch.setattr(figures, "_title_place", lambda ax: {})
    automatic = _draw_all(tmp_path / "automatic", run, SPECS)
    assert [n for n in fixed if fixed[n] != automatic[n]] == []
    signals = [p for p, s in zip(places, SPECS, strict=True) if s.kind == "signals"]
    # an offset of 1e4 on the signals' axis ("+1e4" above it): matplotlib places the title
    assert signals == ([{}] * len(signals) if offset else [{"y": 1.0}] * len(signals))


def _pixels(path, blur: int = 4) -> np.ndarray:
    """The grey levels of a PNG, averaged over ``blur`` x ``blur`` blocks (what anti-aliasing
    spreads over a pixel or two stays in its block)."""
    grey = np.asarray(Image.open(path).convert("L"), dtype=float)
    h, w = (n - n % blur for n in grey.shape)
    return grey[:h, :w].reshape(h // blur, blur, w // blur, blur).mean(axis=(1, 3))


def test_the_png_is_the_pdf_drawing_as_matplotlib_would_rasterise_it(tmp_path):
    """The PNG (the PDF rasterised by pdfium) against matplotlib's own Agg drawing of the same
    figure: the same size at savefig.dpi (5 x 3.2 in at 150 dpi), and the same pixels up to
    anti-aliasing, while the next figure's drawing differs from it far more; two saves give
    the same bytes."""
    run = FakeRun()
    drawings = []
    for i, spec in enumerate(SPECS[:2]):
        fig = draw(spec, run, f"Fig. {spec.number} — {spec.caption}")
        fig.savefig(tmp_path / f"agg{i}.png")  # matplotlib's own raster of this figure
        png, pdf = save(fig, tmp_path / f"fig{i}")
        assert pdf.read_bytes()[:5] == b"%PDF-"
        assert save(draw(spec, run, f"Fig. {spec.number} — {spec.caption}"),
                    tmp_path / f"again{i}")[0].read_bytes() == png.read_bytes()  # fmt: skip
        assert Image.open(png).size == Image.open(tmp_path / f"agg{i}.png").size == (750, 480)
        drawings.append((_pixels(png), _pixels(tmp_path / f"agg{i}.png")))
    (ours, agg), (other, _) = drawings
    same = np.abs(ours - agg).mean()
    assert same < 2.0 and np.abs(ours - other).mean() > 5 * same


def test_an_interrupted_save_leaves_no_half_written_figure(tmp_path, monkeypatch):
    """Interrupted while the PNG is being written: the PDF before it is whole, and no PNG (nor
    its temporary) is there."""
    real = figures._rasterised

    def half_then_interrupt(document: bytes, dpi: float) -> bytes:
        data = real(document, dpi)  # the PDF is written; the PNG's write stops halfway
        monkeypatch.setattr(figures.Path, "write_bytes", _writes_half_then_raises)
        return data

    monkeypatch.setattr(figures, "_rasterised", half_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        save(draw(SPECS[0], FakeRun(), "Fig. 1.1"), tmp_path / "fig")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.pdf"]
    assert (tmp_path / "fig.pdf").read_bytes().rstrip().endswith(b"%%EOF")


def _writes_half_then_raises(self, data: bytes) -> int:
    with open(self, "wb") as f:
        f.write(data[: len(data) // 2])
    raise KeyboardInterrupt
