"""Write the 3D Taylor-Green vortex as a particle file with NumPy alone (for
examples/particles_from_numpy.py):

    python examples/write_taylor_green_3d.py tg3d.npz --L-dx 32

A cell-centred lattice of L_dx^3 particles in the cube [0, L)^3 (2 x 2 x 2 vortex cells,
k = 2 pi / L), u = U sin(kx) cos(ky) cos(kz), v = -U cos(kx) sin(ky) cos(kz), w = 0, the
density of the exact initial pressure p through the linear equation of state
rho = rho0 + p / c0^2 (c0 = U / Ma), and the mass m = rho dx^3.
"""

import argparse

import numpy as np


def main():
    a = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    a.add_argument("out")
    a.add_argument("--L-dx", type=int, default=32)
    a.add_argument("--L", type=float, default=1.0)
    a.add_argument("--U", type=float, default=1.0)
    a.add_argument("--Ma", type=float, default=0.1)
    a.add_argument("--rho0", type=float, default=1.0)
    o = a.parse_args()
    dx = o.L / o.L_dx
    g = (np.arange(o.L_dx) + 0.5) * dx
    x = np.vstack([c.ravel() for c in np.meshgrid(g, g, g, indexing="ij")])
    k = 2 * np.pi / o.L
    u = np.vstack([o.U * np.sin(k * x[0]) * np.cos(k * x[1]) * np.cos(k * x[2]),
                   -o.U * np.cos(k * x[0]) * np.sin(k * x[1]) * np.cos(k * x[2]),
                   np.zeros(x.shape[1])])
    p = (o.rho0 * o.U ** 2 / 16) * (np.cos(2 * k * x[0]) + np.cos(2 * k * x[1])) \
        * (np.cos(2 * k * x[2]) + 2)
    rho = o.rho0 + p / (o.U / o.Ma) ** 2
    np.savez(o.out, x=x, u=u, rho=rho, m=rho * dx ** 3)
    print(f"wrote {o.out}: {x.shape[1]} particles, dx = {dx:g}")


if __name__ == "__main__":
    main()
