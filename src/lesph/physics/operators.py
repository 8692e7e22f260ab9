"""SPH operator building blocks shared by the schemes."""

from ._jit import physics


@physics
def renormalisation_weight_ij(V_j):
    """Weight of x_ji (x) grad_i W_ij in  B_i = sum_j x_ji (x) grad_i W_ij V_j,  L_i = B_i^-1
    [Headway eq. 20; spec §2.2].  On a Cartesian lattice with h = 2 dx, B_i = 0.9992 I.
    """
    return V_j


@physics
def gradient_weight_ij(f_i, f_j, V_j):
    """Weight of grad_i W_ij in the raw difference gradient  sum_j (f_j - f_i) grad_i W_ij V_j;
    multiplied by L_i it is the renormalised gradient <grad f>^L_i, exact for linear f
    [Headway eq. 20].
    """
    return (f_j - f_i) * V_j
