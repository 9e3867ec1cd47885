"""The book's catalogue: its experiments, the figures their captions name, and its claims, as
data beside each experiment's config (``conf/<config>/book.yaml``), read here.

A file has the ``chapter`` (the book's section number that its tables and claims give), a list
of ``experiments`` (``id``, the ``overrides`` of ``conf/<config>.yaml``, ``title``, the
``metric`` of its tables and the ``figures``: :class:`ailc_cli.records.figures.FigureSpec` fields)
and a list of ``claims`` (``id``, ``claim`` in the book's words, ``figure``, the ``test`` of
:mod:`ailc_cli.studies.claims` that checks it on the runs of ``experiments``, and that test's
parameters). An entry with ``variants: [book, corrected]`` stands for one entry per variant:
``{variant}`` in its strings is replaced by it, and an experiment gets ``variant=<it>`` after
its overrides. The catalogue is the files in the order of their config names, each in its
own order, an entry's variants side by side.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ailc_cli.config.checks import CONF_DIR
from ailc_cli.records.figures import FigureSpec

FILE = "book.yaml"


@dataclass
class Experiment:
    """One experiment of the book: a config, its overrides, and the figures its captions name."""

    id: str
    config: str
    overrides: list[str]
    chapter: str
    title: str
    metric: str
    figures: list[FigureSpec] = field(default_factory=list)

    def saving(self) -> list[str]:
        """The save overrides that keep just the traces its figures draw (tables and claims
        read the metrics, which every run keeps): the figures' signals at every grid point (a
        thinned line would not draw the same file), of the iterations they show (first: k = 1,
        last: −1, a joined figure: all); no trace file when every figure is a metric."""
        drawn = [f for f in self.figures if f.kind != "metric"]
        if not drawn:
            return ["save=metrics"]
        names = ",".join(sorted({n for f in drawn for n in f.names}))
        ks = sorted({1 if f.k == "first" else -1 for f in drawn}, reverse=True)
        joined = any(f.kind == "joined" for f in drawn)
        iterations = "null" if joined else f"[{','.join(map(str, ks))}]"
        return [f"save_signals=[{names}]", f"save_iterations={iterations}"]


@dataclass
class Claim:
    """A claim of the book: its words, the figure it refers to, and the ``test`` of
    :mod:`ailc_cli.studies.claims` (with its ``params``) that checks it on the runs of ``needs``."""

    id: str
    chapter: str
    text: str
    figure: str
    test: str
    needs: list[str]
    params: dict


def _files(conf: Path) -> list[tuple[str, dict]]:
    return [(p.parent.name, yaml.safe_load(p.read_text())) for p in sorted(conf.glob(f"*/{FILE}"))]


def _expand(entry: dict) -> list[tuple[str | None, dict]]:
    """``entry`` once, or once per variant with ``{variant}`` replaced in its strings."""

    def fill(value, variant):
        if isinstance(value, str):
            return value.replace("{variant}", variant)
        if isinstance(value, list):
            return [fill(v, variant) for v in value]
        if isinstance(value, dict):
            return {k: fill(v, variant) for k, v in value.items()}
        return value

    variants = entry.get("variants")
    if not variants:
        return [(None, entry)]
    return [(v, fill({k: x for k, x in entry.items() if k != "variants"}, v)) for v in variants]


@functools.cache
def _load(conf: Path) -> tuple[tuple[Experiment, ...], tuple[Claim, ...]]:
    experiments, claims = [], []
    for config, data in _files(conf):
        chapter = str(data["chapter"])
        for entry in data.get("experiments", []):
            for variant, e in _expand(entry):
                overrides = [*e.get("overrides", []), *([f"variant={variant}"] if variant else [])]
                figures = [FigureSpec(str(f["number"]), f["kind"], list(f["names"]), f["caption"],
                                      f.get("k", "last"), bool(f.get("log", False)))
                           for f in e["figures"]]  # fmt: skip
                experiments.append(Experiment(e["id"], config, overrides, chapter, e["title"],
                                              e["metric"], figures))  # fmt: skip
        for entry in data.get("claims", []):
            for _, c in _expand(entry):
                known = ("id", "claim", "figure", "test", "experiments")
                params = {k: v for k, v in c.items() if k not in known}
                claims.append(Claim(c["id"], chapter, c["claim"], str(c["figure"]), c["test"],
                                    list(c["experiments"]), params))  # fmt: skip
    return tuple(experiments), tuple(claims)


def experiments() -> list[Experiment]:
    """Every simulation experiment of the book (:mod:`ailc_cli.studies.catalogue`'s order)."""
    return list(_load(CONF_DIR)[0])


def claims() -> list[Claim]:
    """Every claim of the book's simulation sections that the catalogue tests."""
    return list(_load(CONF_DIR)[1])
