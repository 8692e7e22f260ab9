"""Solid walls of fixed boundary particles: the wall state extrapolated from the fluid
(Adami, Hu & Adams 2012, J. Comput. Phys. 231, 7057-7075)   [docs/physics.md §11.1].

For a wall particle w with fluid neighbours f (W_wf = W(|x_w - x_f|), r_wf = x_w - x_f):

    p_w = [ sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ] / sum_f W_wf     (Adami eq. 27)
    u~_w = 2 u_w - sum_f u_f W_wf / sum_f W_wf                  no-slip (Adami eqs. 22-23)

with u_w the prescribed wall velocity, a_w its acceleration (zero on walls that are fixed or
slide steadily in place, the body's A(t) on a moving body, :mod:`lesph.motion`) and g the body
force per unit mass.  The pressure term sees p_w; the viscous, LES
and continuity terms see u~_w, so that the velocity interpolated at the wall is u_w.
"""

from ._jit import physics


@physics
def wall_pressure_i(sum_pW, g_dot_sum_rho_r_W, sum_W):
    """p_w = [sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf] / sum_f W_wf   [Adami et al.
    2012, eq. 27; docs/physics.md §11.1].  ``g_dot_sum_rho_r_W`` is
    (g - a_w) . sum_f rho_f (x_w - x_f) W_wf: positive below a fluid under gravity g = (0, -g),
    so the wall carries the hydrostatic pressure of its depth.  0 for a wall with no fluid in reach
    (it is then out of reach of the fluid too).  Units: Pa."""
    if sum_W > 0.0:
        return (sum_pW + g_dot_sum_rho_r_W) / sum_W
    return 0.0


@physics
def wall_noslip_velocity_i(u_w, sum_uW, sum_W):
    """One component of u~_w = 2 u_w - sum_f u_f W_wf / sum_f W_wf, the no-slip velocity of a
    wall particle   [Adami et al. 2012, eqs. 22-23; docs/physics.md §11.1]: the fluid velocity
    mirrored through u_w, so that a linear profile interpolates to u_w at the wall.  u_w for a
    wall with no fluid in reach.  Units: m/s."""
    if sum_W > 0.0:
        return 2.0 * u_w - sum_uW / sum_W
    return u_w


@physics
def wall_tangential_velocity_i(u_w, u_mean, moves):
    """One component of the tangential velocity a wall particle has in the continuity term
    [docs/physics.md §11.1]: the motion of its particles -- u_w = 0 of a wall at rest, u_w of a
    moving body (``moves``, :mod:`lesph.motion`) -- and the fluid's Shepard mean ``u_mean``
    (:func:`wall_free_slip_velocity_i`) along an axis on which a wall slides in place
    (u_w != 0 on a body that does not move, a lid whose particles stay where they are).
    A sliding wall's U jumps to the resting side wall's 0 at its ends, and so does the motion
    of the fluid along it against the resting particles: in the divergence either one expands
    a corner of the lid, while the fluid's own velocity continued into the wall adds no
    divergence and no jump.  On resting walls the fluid's mean let the floor's first fluid row
    sink in a dam break.  Units: m/s."""
    if u_w != 0.0 and not moves:
        return u_mean
    return u_w


@physics
def wall_split_velocity_i(u_t, u_n, N_u_t, N_u_n, row):
    """Component a of (I - N) u_t + N u_n = u_t - N u_t + N u_n: a wall particle's velocity
    with its normal components (the range of its normal projector N, :mod:`lesph.geometry`)
    from u_n and its tangential ones from u_t   [docs/physics.md §11.1].  The continuity term
    sees it with u_n the no-slip mirror u~_w (a fluid particle that approaches the wall sees
    the mirrored approach, is compressed and pushed back) and u_t
    :func:`wall_tangential_velocity_i`; a free-slip wall's u~ with u_t the fluid's mean.
    ``N_u_t``, ``N_u_n``: component a of N u_t and N u_n; ``row``: 1 where N's row a is the
    unit row e_a (a normal axis of a box face, edge or corner), 0 where it is zero (a
    tangential axis), -1 otherwise: along a box's axes the formula is u_n's or u_t's component,
    taken as such (exactly, also where the compiler reassociates).  Units: m/s."""
    if row == 1:
        return u_n
    if row == 0:
        return u_t
    return (u_t - N_u_t) + N_u_n


@physics
def wall_free_slip_velocity_i(sum_uW, sum_W):
    """One tangential component of u~_w at a free-slip wall: the fluid's Shepard mean
    sum_f u_f W_wf / sum_f W_wf, so the fluid sees no velocity difference across the wall and no
    shear (Adami et al. 2012, §2.3; the normal components keep the mirror of
    :func:`wall_noslip_velocity_i`).  0 with no fluid in reach.  Units: m/s."""
    if sum_W > 0.0:
        return sum_uW / sum_W
    return 0.0


@physics
def rigid_body_velocity_i(V, Omega_x_r):
    """One component of u_w = V + Omega x r, the velocity of a point of a rigid body at
    r = x - c from its pivot c, with V the pivot's velocity and Omega the angular velocity
    [docs/physics.md §11.8] (2D: Omega x r = Omega (-r_y, r_x)).  Units: m/s."""
    return V + Omega_x_r


@physics
def rigid_body_acceleration_i(A, alpha_x_r, Omega_x_Omega_x_r):
    """One component of a_w = A + alpha x r + Omega x (Omega x r), the acceleration of a point
    of a rigid body at r = x - c from its pivot (A the pivot's acceleration, alpha = dOmega/dt;
    the last term the centripetal one, -|Omega|^2 r in 2D)   [docs/physics.md §11.8].
    Units: m/s^2."""
    return A + alpha_x_r + Omega_x_Omega_x_r
