"""The compiled per-iteration metrics (ailc_cli/records/metrics.py) against numpy's own
computation of the same quantities, to the bit: what a run's summary held before they were
compiled."""

import numpy as np
import pytest

from ailc_cli.records.metrics import _columns, _inside


@pytest.mark.parametrize("n", [1, 2, 9, 130, 1001, 10001, 100003])
def test_columns_are_numpys_trapezoid_of_squares_and_peak(n):
    rng = np.random.default_rng(7 + n)
    S = rng.standard_normal((n + 5, 6)) * 10.0 ** rng.uniform(-4, 4, (n + 5, 6))
    t = np.arange(n + 5) * 1e-3
    cols = np.array([4, 0, 2], dtype=np.int64)
    terms, peaks = np.empty((2, n - 1)), np.empty(3)  # the terms of the first two columns
    _columns(S, n, t[:n], cols, terms, peaks)
    for j, c in enumerate(cols):
        if j < 2:
            assert terms[j].sum() == np.trapezoid(S[:n, c] ** 2, t[:n])
        assert peaks[j] == np.max(np.abs(S[:n, c]))


def test_a_nan_is_the_peak_as_in_numpy():
    S = np.ones((50, 2))
    S[20, 1] = np.nan
    terms, peaks = np.empty((2, 49)), np.empty(2)
    _columns(S, 50, np.arange(50.0), np.array([0, 1], dtype=np.int64), terms, peaks)
    assert peaks[0] == 1.0 and np.isnan(peaks[1]) and np.isnan(np.max(np.abs(S[:, 1])))
    assert np.isnan(terms[1].sum())


def test_inside_counts_and_first_failure_as_numpy():
    rng = np.random.default_rng(3)
    e_s, eta = rng.standard_normal(1000), np.abs(rng.standard_normal(1000))
    inside = np.abs(e_s) <= 1.5 * eta
    out = np.empty(2, dtype=np.int64)
    _inside(e_s, eta, 1.5, out)
    assert out[0] / e_s.size == float(np.mean(inside)) and out[1] == int(np.argmin(inside))
    _inside(np.zeros(5), np.ones(5), 1.0, out)
    assert list(out) == [5, -1]
