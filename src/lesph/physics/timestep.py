"""Time-step limits   [docs/physics.md §6.3]. Each returns a time (s)."""

import math


def dt_acoustic(C_a, h, c0, u_max):
    """dt_a = C_a h / (c0 + U_max)   [docs/physics.md §6.3]."""
    return C_a * h / (c0 + u_max)


def dt_viscous(C_nu, h, nu):
    """dt_nu = C_nu h^2 / nu   [docs/physics.md §6.3] (inf for nu = 0)."""
    return C_nu * h * h / nu if nu > 0 else math.inf


def dt_force(C_f, h, a_max):
    """dt_f = C_f sqrt(h / max|a_i|)   [docs/physics.md §6.3] (inf when no particle accelerates)."""
    return C_f * math.sqrt(h / a_max) if a_max > 0 else math.inf
