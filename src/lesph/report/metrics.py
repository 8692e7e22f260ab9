"""The numbers of a report, computed from run data: spectra and their slopes, the budget ratios,
pressure noise, transition times and energy histories."""

from __future__ import annotations

import numpy as np

from ..kernels import kernel_radius, smoothing_length
from ..spectra import (energy_share_in_modes, energy_spectrum, enstrophy_spectrum,
                       parseval_residual, taylor_green_modes, variance_share_above)

N0 = 4 * np.sqrt(2.0)          # |n| of the Taylor-Green modes, the seed's k_0 L/(2 pi) = 5.66


def n_R(L_dx: int) -> float:
    """Integer wavenumber of k_R = 2 pi/R: L/R = (L/dx) / (R/dx) = L_dx / 4."""
    return L_dx / kernel_radius(smoothing_length(1.0))


def slope(n, E, lo, hi) -> float:
    """Least-squares slope of log E on log n over lo <= n <= hi (E > 0); NaN if < 3 points."""
    n, E = np.asarray(n, float), np.asarray(E, float)
    m = (n >= lo) & (n <= hi) & (E > 0)
    if m.sum() < 3:
        return float("nan")
    return float(np.polyfit(np.log(n[m]), np.log(E[m]), 1)[0])


def spectrum_numbers(E, Z, L_dx) -> dict:
    """Slopes of E in the inverse (2..5) and direct (6..n_R/2) ranges, of Z in the direct
    range, and the energy share of the band k_R/2 < k < k_R."""
    n = np.arange(E.size)
    nR = n_R(L_dx)
    band = (n > nR / 2) & (n < nR)
    return {"slope_inverse": slope(n, E, 2, 5), "slope_direct": slope(n, E, 6, nR / 2),
            "slope_Z_direct": slope(n, Z, 6, nR / 2),
            "band_share": float(E[band].sum() / E[1:].sum())}


def spectra(run, t):
    """(E(n)/U^2, Z(n) (L/U)^2, MLS holes, Parseval residual) of the run's snapshot at t, or
    None without a snapshot there."""
    ug, holes = run.velocity_grid(t)
    if ug is None:
        return None
    E = energy_spectrum(ug) / run.U ** 2
    Z = enstrophy_spectrum(ug, run.L) * (run.L / run.U) ** 2
    return E, Z, holes, parseval_residual(ug)


def transition_time(t, outside, level=0.5) -> float:
    """First time at which ``outside`` (share of the energy outside the Taylor-Green modes)
    reaches ``level``, linear between samples; NaN if never."""
    t, f = np.asarray(t, float), np.asarray(outside, float)
    above = np.flatnonzero(f >= level)
    if above.size == 0:
        return float("nan")
    k = above[0]
    if k == 0:
        return float(t[0])
    return float(t[k - 1] + (level - f[k - 1]) * (t[k] - t[k - 1]) / (f[k] - f[k - 1]))


def outside_tg(run) -> tuple[np.ndarray, np.ndarray]:
    """(t, share of the gridded kinetic energy outside the four Taylor-Green modes)."""
    modes = taylor_green_modes(4)
    ts, fs = [], []
    for t in run.times():
        ug, _ = run.velocity_grid(t)
        if ug is None:
            continue
        ts.append(t)
        fs.append(1.0 - energy_share_in_modes(ug, modes))
    return np.array(ts), np.array(fs)


def has_budget(run) -> bool:
    return "Q_nu" in run.series and bool(np.isfinite(run.series["Q_nu"]).all())


def budget_numbers(run) -> dict:
    """Heats over E_K(0) at the last time, Q_nu/(Q_T + Q_delta), and the closure residual over
    the dissipated energy at the end and its largest magnitude over the run."""
    q = run.series
    E0 = q["E_K"][0]
    dis = q["Q_nu"] + q["Q_T"] + q["Q_delta"]
    les = q["Q_T"][-1] + q["Q_delta"][-1]
    return {"t": q["t"][-1] * run.U / run.L,
            **{k: q[k][-1] / E0 for k in ("Q_nu", "Q_T", "Q_delta", "Q_PST", "E_K")},
            "ratio": q["Q_nu"][-1] / les if les > 0 else float("inf"),
            "residual": q["E_residual"][-1] / dis[-1],
            "residual_max": float(np.max(np.abs(q["E_residual"][1:]) /
                                         np.maximum(dis, 1e-300)[1:]))}


def pressure_fluctuation(run, t):
    """(p - <p>)/(rho0 U^2) gridded at t, or None without a snapshot."""
    pg = run.grid(t, "p")
    return None if pg is None else (pg - np.nanmean(pg)) / (run.rho0 * run.U ** 2)


def pressure_noise(p_fluct, L_dx) -> float:
    """Share of the pressure variance above k_R/2."""
    return variance_share_above(np.nan_to_num(p_fluct), n_R(L_dx) / 2)


def history(run) -> dict:
    """tU/L, E_K/E_K(0), Z/Z(0) and the transition time (U/L units) of a run."""
    q = run.series
    ts, fs = outside_tg(run)
    return {"t": q["t"] * run.U / run.L, "E_K": q["E_K"] / q["E_K"][0],
            "enstrophy": q["enstrophy"] / q["enstrophy"][0],
            "t_tr": transition_time(ts * run.U / run.L, fs)}


def at_times(t, y, times) -> list[float | None]:
    """y interpolated at each of ``times`` (None past the end of t)."""
    return [float(np.interp(s, t, y)) if s <= t[-1] * (1 + 1e-9) else None for s in times]
