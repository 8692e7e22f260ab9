"""lesph.callbacks: a callback runs at its simulated times (the step lands there), at its step
counts and at the end; one on steps alone leaves the run bitwise as it is without it; bad
schedules are one-line errors."""

import math

import numpy as np
import pytest

from lesph.callbacks import Callback
from lesph.config import ConfigError
from lesph.simulation import Simulation
from test_simulation import tg_params


def run(callbacks, **over):
    sim = Simulation(tg_params(time__max_steps=12, **over))
    sim.initialise()
    sim.run(progress=False, callbacks=callbacks)
    return sim


def test_callbacks_run_on_their_schedules():
    at_t, at_steps, at_end = [], [], []
    every = 1.5e-3                            # about a third of the first steps' dt
    sim = run([Callback(lambda s: at_t.append(s.t), every_t=every),
               Callback(lambda s: at_steps.append(s.step_count), every_steps=4),
               Callback(lambda s: at_end.append(s.step_count), at_end=True)])
    assert len(at_t) >= 2
    for k, t in enumerate(at_t, start=1):    # landed on every multiple, none skipped
        assert math.isclose(t, k * every, rel_tol=1e-12), (k, t)
    assert at_steps == [4, 8, 12]
    assert at_end == [sim.step_count] == [12]
    assert any("callback" in row[3] for row in sim.series)      # the dt limit says why


def test_a_callback_on_steps_leaves_the_run_bitwise():
    seen = []
    a = run([Callback(lambda s: seen.append(float(np.asarray(s.state.u).max())),
                      every_steps=1)])
    b = run([])
    assert len(seen) == 12
    for f in ("x", "u", "rho"):
        assert np.array_equal(getattr(a.state, f), getattr(b.state, f)), f


@pytest.mark.parametrize("kw, msg", [
    ({}, "give every_t, every_steps, every_wall or at_end"),
    ({"every_t": -1.0}, "every_t must be a finite number >= 0"),
    ({"every_steps": 2.5}, "every_steps must be a whole number"),
    ({"every_wall": math.inf}, "every_wall must be a finite number"),
])
def test_bad_callbacks_are_one_line(kw, msg):
    with pytest.raises(ConfigError, match=msg) as e:
        Callback(lambda s: None, **kw)
    assert "\n" not in str(e.value)
    with pytest.raises(ConfigError, match="must be a function"):
        Callback(3, every_steps=1)
