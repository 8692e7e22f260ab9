import numba as nb


def physics(f):
    """Decorator for physics functions: inlined into every gather body that calls them."""
    return nb.njit(inline="always", cache=True)(f)
