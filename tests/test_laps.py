"""simulator.laps: each part of a step gets the time since the previous call, in order."""
import time

from simulator.laps import Laps, no_lap


def test_laps_add_the_time_since_the_previous_call_to_each_part():
    laps = Laps()
    for _ in range(3):
        laps.start()
        time.sleep(0.002)
        laps("a")
        time.sleep(0.006)
        laps("b")
        time.sleep(0.05)  # between two stretches: nobody's part after the next start()
    assert list(laps.seconds) == ["a", "b"]
    # sleep() waits at least as long as asked: the parts hold at least their sleeps, and the
    # 0.15 s spent between stretches went to neither (a loose upper bound for a busy machine)
    assert 0.006 <= laps.seconds["a"] < 0.1 and 0.018 <= laps.seconds["b"] < 0.12
    assert no_lap("anything") is None
