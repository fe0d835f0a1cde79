import numba
import pytest

from simulator.config import ConfigError
from simulator.threads import use_threads


def test_use_threads_sets_numbas_thread_count():
    before = numba.get_num_threads()
    try:
        assert use_threads(1) == 1 and numba.get_num_threads() == 1
    finally:
        numba.set_num_threads(before)


@pytest.mark.parametrize("bad", [0, -1, numba.config.NUMBA_NUM_THREADS + 1, 1.5, "2", True])
def test_a_thread_count_numba_cannot_give_is_refused_naming_the_key_and_bound(bad):
    before = numba.get_num_threads()
    with pytest.raises(ConfigError) as err:
        use_threads(bad, name="threads (the rule's threads)")
    message = str(err.value)
    assert "threads (the rule's threads)=" in message
    assert f"[1, {numba.config.NUMBA_NUM_THREADS}]" in message and "NUMBA_NUM_THREADS" in message
    assert numba.get_num_threads() == before  # nothing was changed
