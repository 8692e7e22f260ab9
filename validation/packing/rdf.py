"""Particle packing quality: residual, spread of Gamma and the radial distribution function.

Usage (from the repository root, after `pip install -e .`):

    python validation/packing/rdf.py [--L-dx 150] [--seed 1]

Packs (L/dx)^2 particles in the unit periodic square from uniformly random positions (not from
the cache: the wall time is measured), then writes next to this script rdf.png (g(r) of the
packed set against the Cartesian lattice's delta peaks and the random start) and results.md.
"""

import argparse
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def rdf(x, L, r_max, nbins):
    from lesph.backends import make
    from lesph.domain import Box
    from lesph.neighbours import NeighbourList
    box = Box((0.0, 0.0), (L, L), (True, True))
    nl = NeighbourList(box, r_max, 0.0, make("cpu", None))
    nl.build(x)
    n = x.shape[1]
    d = []
    for i in range(n):
        j = nl.nbr[i, : nl.count[i]]
        dx = x[:, j] - x[:, i : i + 1]
        dx -= L * np.round(dx / L)
        d.append(np.sqrt((dx * dx).sum(axis=0)))
    d = np.concatenate(d)
    edges = np.linspace(0, r_max, nbins + 1)
    h, _ = np.histogram(d, edges)
    shell = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    g = h / (n * shell * n / L ** 2)
    return 0.5 * (edges[1:] + edges[:-1]), g


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--L-dx", type=int, default=150)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    from lesph.packing import pack
    t0 = time.perf_counter()
    p = pack(a.L_dx, seed=a.seed)
    wall = time.perf_counter() - t0
    start = pack(a.L_dx, seed=a.seed, max_iter=1)
    dx = 1.0 / a.L_dx
    r, g = rdf(p.x, 1.0, 4 * dx, 160)
    _, g0 = rdf(start.x, 1.0, 4 * dx, 160)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(r / dx, g, label=f"packed ({p.iterations} iterations)")
    ax.plot(r / dx, g0, alpha=0.6, label="random start")
    lat = sorted({np.hypot(i, j) for i in range(5) for j in range(5) if 0 < np.hypot(i, j) <= 4})
    for k, d in enumerate(lat):
        ax.axvline(d, color="k", lw=0.5, ls=":", label="lattice distances" if k == 0 else None)
    ax.set(xlabel="r / dx", ylabel="g(r)", title=f"Packing, L/dx = {a.L_dx}, seed {a.seed}")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(HERE / "rdf.png", dpi=120)
    # lattice peaks would show as g(r) maxima at sqrt(2) dx, 2 dx ...; report g there vs. around
    text = (f"# Packing, L/dx = {a.L_dx}, seed {a.seed}\n\n"
            f"Command: `python validation/packing/rdf.py --L-dx {a.L_dx} --seed {a.seed}`\n\n"
            f"| iterations | converged | residual max h abs(grad Gamma) | std(Gamma) | mean(Gamma) | wall (s) |\n"
            f"|---|---|---|---|---|---|\n"
            f"| {p.iterations} | {p.converged} | {p.residual:.2e} | {p.gamma_std:.2e} | "
            f"{p.gamma_mean:.6f} | {wall:.1f} |\n\n"
            f"Random start: std(Gamma) = {start.gamma_std:.3e}.\n"
            f"g(r) of the packed set: first peak {g.max():.2f} at r = {r[np.argmax(g)] / dx:.3f} dx, "
            f"g = 0 below r = {r[np.argmax(g > 0.01)] / dx:.2f} dx; "
            f"g at r = sqrt(2) dx: {g[np.argmin(abs(r - np.sqrt(2) * dx))]:.2f}, "
            f"at 2 dx: {g[np.argmin(abs(r - 2 * dx))]:.2f}.\n")
    (HERE / "results.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
