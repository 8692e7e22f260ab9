"""Output schedules."""

import math

from lesph.schedule import StepSchedule, TimeSchedule, next_time


def test_next_time_tolerates_round_off():
    assert next_time(0.0, 0.1) == 0.1
    assert next_time(0.30000000000000004, 0.1) == 0.4        # 0.3 reached: the next is 0.4
    assert next_time(0.2999999999, 0.1) == 0.30000000000000004
    assert next_time(5.0, 0.0) == math.inf


def test_schedules():
    s = TimeSchedule(0.5, t=0.2)
    assert s.next == 0.5 and not s.due(0.49, 1e-9) and s.due(0.5 - 1e-12, 1e-9)
    s.advance(0.5)
    assert s.next == 1.0
    assert not TimeSchedule(0.0).due(1e9, 0.0)
    st = StepSchedule(3)
    assert [k for k in range(10) if st.due(k)] == [0, 3, 6, 9]
    assert not any(StepSchedule(0).due(k) for k in range(5))
