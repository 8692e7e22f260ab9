"""Report numbers: spectrum slopes, transition time, budget ratios, band share, n_R."""

import numpy as np
import pytest

from lesph.report import metrics


def test_slope_and_transition_time():
    n = np.arange(40.0)
    E = np.where(n > 0, 3.0 * np.maximum(n, 1) ** -3.0, 0.0)
    assert abs(metrics.slope(n, E, 6, 20) + 3.0) < 1e-12
    assert np.isnan(metrics.slope(n, E, 6, 7))
    t = np.array([0.0, 1.0, 2.0, 3.0])
    assert metrics.transition_time(t, [0.0, 0.2, 0.6, 0.9]) == pytest.approx(1.75)
    assert np.isnan(metrics.transition_time(t, [0.0, 0.1, 0.2, 0.3]))


def test_spectrum_numbers_and_n_R():
    assert metrics.n_R(300) == 75.0                    # L/R with R = 4 dx
    n = np.arange(151.0)
    E = np.zeros_like(n)
    E[1:] = n[1:] ** -3.0
    E[50:75] *= 2.0                                    # extra energy in the band k_R/2..k_R
    num = metrics.spectrum_numbers(E, E, 300)
    band = (n > 37.5) & (n < 75.0)
    assert num["band_share"] == pytest.approx(E[band].sum() / E[1:].sum(), rel=1e-15)
    assert num["slope_direct"] == pytest.approx(-3.0, abs=1e-12)
    assert metrics.at_times(np.array([0.0, 1.0]), np.array([2.0, 4.0]), [0.5, 2.0]) == [3.0, None]
