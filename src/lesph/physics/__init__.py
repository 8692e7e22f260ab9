"""Every equation of lesph, once: small njit functions of scalars and tuples, named after the term.

Pair functions end in ``_ij`` and per-particle functions in ``_i``; each docstring gives the
formula, the source tag, units and sign convention.  The functions take no arrays, allocate
nothing and raise nothing, so the same code compiles for the CPU (``numba.njit``) and for a
``numba.cuda`` kernel.  Conventions: ``x_ji = x_j - x_i``, ``grad_i W_ij = F(r) x_ij`` points from
i towards j (see :mod:`lesph.kernels`), ``V_j = m_j / rho_j``.
"""
