"""The book's claims, tested on the runs of ``ailc book``: the tests that a claim of the
catalogue (``conf/<config>/book.yaml``, :mod:`ailc_cli.studies.catalogue`) names, and the claims
report.

A test takes the runs by experiment id, the claim's experiments and its parameters, and returns
(reproduced, what was measured):

- ``falls`` (one experiment; ``metric``, ``factor`` = 0.5, ``rebound``): the metric's last
  value is below ``factor`` × its first; with ``rebound`` also within ``rebound`` × its
  smallest (an error that falls and grows back is not counted);
- ``worse`` (baseline, reference; ``metric``, ``factor`` = 5): the baseline's last value is
  above ``factor`` × the reference's;
- ``lower`` (a, b; ``metric``, ``only_slightly``): a ends below b at the same k (by less than
  ×2 with ``only_slightly``);
- ``settles`` (one experiment; ``signal`` = zeta, ``factor`` = 0.1): the change of the signal
  over the last iteration (metric ``change_<signal>``) is below ``factor`` × that over the
  first.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ailc_cli.records.figures import Run
from ailc_cli.records.tables import to_markdown
from ailc_cli.studies.catalogue import Claim, claims


def first_and_last(run: Run, metric: str) -> tuple[float, float]:
    """The first and the last value of metric column ``metric`` of a run."""
    _, values = run.metric(metric)
    return float(values[0]), float(values[-1])


def falls(runs: dict[str, Run], exp_id: str, metric: str, factor: float = 0.5,
          rebound: float | None = None) -> tuple[bool, str]:  # fmt: skip
    k, values = runs[exp_id].metric(metric)
    first, last = float(values[0]), float(values[-1])
    if first == 0.0:
        return False, f"{metric} = 0 in every iteration"
    low = int(np.argmin(values))
    text = f"{metric}: {first:.4g} → {last:.4g} (×{last / first:.3g})"
    ok = last < factor * first
    if last > 2.0 * values[low]:
        text += f"; it was {values[low]:.4g} at k = {int(k[low])}"
    if rebound is not None:
        ok = ok and last <= rebound * values[low]
    return bool(ok), text


def worse(runs: dict[str, Run], base: str, ref: str, metric: str,
          factor: float = 5.0) -> tuple[bool, str]:  # fmt: skip
    b, r = first_and_last(runs[base], metric)[1], first_and_last(runs[ref], metric)[1]
    return b > factor * r, f"{metric} at the last k: {b:.4g} (baseline) vs {r:.4g} (×{b / r:.3g})"


def lower(runs: dict[str, Run], a: str, b: str, metric: str,
          only_slightly: bool = False) -> tuple[bool, str]:  # fmt: skip
    ka, va = runs[a].metric(metric)
    kb, vb = runs[b].metric(metric)
    k = int(min(ka[-1], kb[-1]))
    x, y = float(va[k - 1]), float(vb[k - 1])
    ok = x < y and (not only_slightly or x > 0.5 * y)
    return ok, f"{metric} at k = {k}: {x:.4g} ({a}) vs {y:.4g} ({b}) (×{x / y:.3g})"


def settles(runs: dict[str, Run], exp_id: str, signal: str = "zeta",
            factor: float = 0.1) -> tuple[bool, str]:  # fmt: skip
    first, last = first_and_last(runs[exp_id], f"change_{signal}")
    change = [abs(first), abs(last)]
    ok = change[1] < factor * max(change[0], 1e-300)
    return ok, f"|Δζ| over iteration 1: {change[0]:.4g}; over the last: {change[1]:.4g}"


TESTS = {"falls": falls, "worse": worse, "lower": lower, "settles": settles}


def check(claim: Claim, runs: dict[str, Run]) -> tuple[bool, str]:
    """(reproduced, measured) of ``claim`` on ``runs`` (by experiment id)."""
    return TESTS[claim.test](runs, *claim.needs, **claim.params)


CLAIM_COLUMNS = ["id", "chapter", "claim", "figure", "test", "experiments", "measured", "verdict"]


def evaluate_claims(out: Path, results: dict[str, dict], chapters: list[str] | None) -> list[dict]:
    rows = []
    for c in claims():
        if chapters is not None and c.chapter.split(".")[0] not in chapters:
            continue
        missing = [e for e in c.needs if results.get(e, {}).get("status") not in ("complete",)]
        row = {
            "id": c.id,
            "chapter": c.chapter,
            "claim": c.text,
            "figure": c.figure,
            "test": c.test,
            "experiments": " ".join(c.needs),
        }
        if missing:
            reasons = "; ".join(
                f"{e}: {results.get(e, {}).get('status', 'not run')} "
                f"{results.get(e, {}).get('reason', '')}".strip()
                for e in missing
            )
            row.update(measured=reasons, verdict="not run")
        else:
            ok, measured = check(c, {e: Run(out / "runs" / e) for e in c.needs})
            row.update(measured=measured, verdict="reproduced" if ok else "not reproduced")
        rows.append(row)
    return rows


def claims_markdown(rows: list[dict]) -> str:
    head = (
        "# Claims of the book's simulation sections, tested\n\n"
        "Each row: a claim in the book's words, the figure it refers to, the test and its "
        "experiments, what our run measured, and whether it reproduces the claim.\n\n"
        "Tests: *falls* — the metric's last value is below a factor (0.1 or 0.5) of its first; "
        "for the claims that errors decrease *along the iteration axis* (or that a scheme "
        "learns) also within 2× of its smallest value, so that an error which falls and grows "
        'back is not counted ("it was … at k = …" names the smallest); *worse* — the '
        "baseline's last value is above a factor (5 or 10) of the AILC's; *lower* — one "
        "experiment ends below the other at the same k (*only slightly*: by less than ×2); "
        "*settles* — the change of ζ over the last iteration is below 0.1 × its change over "
        "the first.\n\n"
    )
    return head + to_markdown(rows, CLAIM_COLUMNS)


def parse_claims(text: str) -> list[dict]:
    """Read back the table that :func:`claims_markdown` writes."""
    lines = [ln for ln in text.splitlines() if ln.startswith("|")]
    keys = [k.strip() for k in lines[0].strip("|").split("|")]
    rows = []
    for line in lines[2:]:
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip()[1:-1])]
        rows.append(dict(zip(keys, cells, strict=True)))
    return rows
