"""The markdown tables of a report, from the numbers of :mod:`lesph.report.metrics`."""

from __future__ import annotations

from .metrics import spectrum_numbers


def spectra_table(spec: dict) -> list[str]:
    """spec: {(run, t): (E, Z, holes, parseval)} in report order."""
    lines = ["| scheme | Re | L/Δx | tU/L | slope E, 2 ≤ n ≤ 5 | slope E, 6 ≤ n ≤ n_R/2 | "
             "slope Z, 6 ≤ n ≤ n_R/2 | E share k_R/2…k_R | Parseval residual | MLS holes |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for (r, t), (E, Z, holes, pars) in spec.items():
        num = spectrum_numbers(E, Z, r.L_dx)
        lines.append(
            f"| {r.name} | {r.Re:.0e} | {r.L_dx} | {t:g} | {num['slope_inverse']:.2f} "
            f"| {num['slope_direct']:.2f} | {num['slope_Z_direct']:.2f} | "
            f"{num['band_share']:.2e} | {pars:.1e} | {holes} |")
    return lines


def budget_table(rows) -> list[str]:
    """rows: [(run, budget_numbers)]."""
    lines = ["| scheme | Re | L/Δx | tU/L | Q_ν/E_K(0) | Q_T/E_K(0) | Q_δ/E_K(0) | Q_PST/E_K(0) | "
             "Q_ν/(Q_T+Q_δ) | E_K/E_K(0) | closure residual / dissipated |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r, b in rows:
        lines.append(f"| {r.name} | {r.Re:.0e} | {r.L_dx} | {b['t']:.3g} | "
                     f"{b['Q_nu']:.4f} | {b['Q_T']:.4f} | {b['Q_delta']:.4f} | "
                     f"{b['Q_PST']:.2e} | {b['ratio']:.3g} | {b['E_K']:.4f} | "
                     f"{b['residual']:.2e} (max {b['residual_max']:.2e}) |")
    return lines


def pressure_table(rows) -> list[str]:
    """rows: [(scheme, Re, L/dx, tU/L, rms, noise share)]."""
    lines = ["| scheme | Re | L/Δx | tU/L | p' rms/(ρ0U²) | variance share above k_R/2 |",
             "|---|---|---|---|---|---|"]
    for s, Re, L_dx, t, rms, share in rows:
        lines.append(f"| {s} | {Re:.0e} | {L_dx} | {t:g} | {rms:.4f} | {share:.4f} |")
    return lines


def _values(v) -> str:
    return ", ".join("–" if x is None else f"{x:.4f}" for x in v)


def histories_table(rows, times) -> list[str]:
    """rows: [(name, steps, wall, t_tr, E_K at times, Z at times)] (steps, wall None for a
    reference)."""
    ts_ = ", ".join(f"{t:g}" for t in times)
    lines = [f"| run | steps | wall (s) | t_tr U/L (energy outside the TG modes > 1/2) | "
             f"E_K/E_K(0) at t = {ts_} | Z/Z(0) at t = {ts_} |", "|---|---|---|---|---|---|"]
    for name, steps, wall, t_tr, E, Z in rows:
        st = "–" if steps is None else f"{steps}"
        wa = "–" if wall is None else f"{wall:.0f}"
        lines.append(f"| {name} | {st} | {wa} | {t_tr:.3f} | {_values(E)} | {_values(Z)} |")
    return lines
