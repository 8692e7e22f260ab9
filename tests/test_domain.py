import numpy as np
import pytest

from lesph.domain import Box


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


def test_non_periodic_axis_not_wrapped_and_lost_reported():
    box = Box((0.0, 0.0), (1.0, 1.0), (True, False))
    x = np.array([[1.5, 0.5], [0.5, 1.2]])
    box.wrap(x)
    assert x[0, 0] == 0.5 and x[1, 1] == 1.2
    assert list(box.outside(x)) == [1]


def test_invalid_box():
    with pytest.raises(ValueError):
        Box((0.0, 0.0), (1.0, 0.0), (True, True))
