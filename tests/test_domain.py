import numpy as np
import pytest

from lesph.domain import Box, minimum_image, wrap
from helpers import BE


def test_wrap_faces_exactly_once():
    box = Box((0.0, -1.0), (2.0, 1.0), (True, True))
    x = np.array([[0.0, 2.0, -1e-17, 2.0 - 1e-16, 4.0, -2.0, 1.3],
                  [1.0, -1.0, 0.5, 0.999999999, -3.0, 0.0, 2.6]])
    box.wrap(x)
    assert np.all(x[0] >= 0.0) and np.all(x[0] < 2.0)
    assert np.all(x[1] >= -1.0) and np.all(x[1] < 1.0)
    assert x[0, 1] == 0.0          # on the upper face -> lower face
    assert x[1, 0] == -1.0         # on the upper face of y -> lower face
    assert x[0, 4] == 0.0 and x[1, 4] == -1.0
    assert x[0, 6] == 1.3 and x[1, 6] == pytest.approx(0.6)


def test_non_periodic_axis_not_wrapped():
    box = Box((0.0, 0.0), (1.0, 1.0), (True, False))
    x = np.array([[1.5, 0.5], [0.5, 1.2]])
    box.wrap(x)
    assert x[0, 0] == 0.5 and x[1, 1] == 1.2


def test_wrap_body_equals_host_wrap():
    """The backend's wrap (a body) and Box.wrap apply the same function: bitwise equal."""
    rng = np.random.default_rng(4)
    box = Box((0.0, -1.0, 0.5), (2.0, 1.0, 1.5), (True, True, False))
    x = rng.uniform(-5, 5, (3, 500))
    a, b = x.copy(), x.copy()
    box.wrap(a)
    wrap(BE, box, b)
    assert np.array_equal(a, b)


def test_minimum_image():
    L = 2.0
    assert minimum_image(1.2, L, 1) == pytest.approx(-0.8)
    assert minimum_image(-1.2, L, 1) == pytest.approx(0.8)
    assert minimum_image(1.0, L, 1) == 1.0            # exactly half the box: unchanged
    assert minimum_image(0.3, L, 1) == 0.3
    assert minimum_image(1.7, L, 0) == 1.7            # not periodic: unchanged


def test_invalid_box():
    with pytest.raises(ValueError):
        Box((0.0, 0.0), (1.0, 0.0), (True, True))
