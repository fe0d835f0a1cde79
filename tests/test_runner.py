"""Progress, checkpoints and resume of long runs, on a small fluid run (bitwise reproducible)."""
import io as stdio
import os
import pickle
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from simulator import runner
from simulator.lbm.boundaries import make_boundaries
from simulator.lbm.collision import Relaxation
from simulator.lbm.solver import Fluid, FluidState, advance


def channel():
    fluid = Fluid(Relaxation.mrt(0.7), make_boundaries("walls"), force_lu=(1e-6, 0.0))
    return fluid, FluidState.uniform(12, 6)


def test_chunking_and_resume_give_the_bitwise_same_state(tmp_path):
    fluid, _ = channel()
    adv = lambda s, n: advance(fluid, s, n, check_every=50)
    reference = adv(channel()[1], 600)  # a step reuses its input's buffers: fresh states below
    ck = tmp_path / "checkpoint.pkl"
    # A run that checkpoints at every chunk and is "killed" after 250 steps...
    part = runner.run_steps(channel()[1], adv, 250, chunk=50, checkpoint_path=ck, checkpoint_every_s=0.0,
                            fingerprint="case-a")
    assert part.step == 250
    # ...then resumed to the full length.
    final = runner.run_steps(channel()[1], adv, 600, chunk=70, checkpoint_path=ck, fingerprint="case-a",
                             resume=True)
    assert final.step == 600
    assert np.array_equal(final.f, reference.f)


def test_resume_refuses_a_checkpoint_of_another_run_or_a_missing_one(tmp_path):
    fluid, state = channel()
    adv = lambda s, n: advance(fluid, s, n)
    ck = tmp_path / "checkpoint.pkl"
    runner.run_steps(state, adv, 20, chunk=10, checkpoint_path=ck, checkpoint_every_s=0.0, fingerprint="a")
    with pytest.raises(runner.CheckpointError, match="another run"):
        runner.run_steps(state, adv, 40, chunk=10, checkpoint_path=ck, fingerprint="b", resume=True)
    with pytest.raises(runner.CheckpointError, match="no checkpoint"):
        runner.run_steps(state, adv, 40, chunk=10, checkpoint_path=tmp_path / "none.pkl", resume=True)
    ck.write_bytes(b"truncated")
    with pytest.raises(runner.CheckpointError, match="cannot be read"):
        runner.run_steps(state, adv, 40, chunk=10, checkpoint_path=ck, fingerprint="a", resume=True)
    # a checkpoint of another layout (an older format) is refused before its state is read
    runner.run_steps(state, adv, 20, chunk=10, checkpoint_path=ck, checkpoint_every_s=0.0,
                     fingerprint="a")
    header = runner.peek_checkpoint(ck)
    with open(ck, "rb") as fh:
        pickle.load(fh)
        rest = fh.read()
    ck.write_bytes(pickle.dumps(header | {"format": runner.CHECKPOINT_FORMAT - 1}) + rest)
    with pytest.raises(runner.CheckpointError, match="unknown format"):
        runner.run_steps(state, adv, 40, chunk=10, checkpoint_path=ck, fingerprint="a", resume=True)


def test_a_killed_writer_leaves_the_previous_checkpoint_intact(tmp_path):
    # The child saves one checkpoint, then is killed while "writing" the next one (inside
    # atomic_path); the file on disk must still be the first, complete checkpoint.
    ck = tmp_path / "checkpoint.pkl"
    code = textwrap.dedent(f"""
        import os, signal
        from simulator import runner
        from simulator.io import atomic_path
        runner.save_checkpoint({str(ck)!r}, runner.Checkpoint(7, {{"x": 1}}, "fp"))
        with atomic_path({str(ck)!r}) as tmp:
            open(tmp, "wb").write(b"half")
            os.kill(os.getpid(), signal.SIGKILL)
    """)
    proc = subprocess.run([sys.executable, "-c", code])
    assert proc.returncode == -signal.SIGKILL
    assert runner.load_checkpoint(ck, "fp").steps_done == 7
    leftovers = [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]
    assert leftovers  # the half-written temporary is left beside, never under the real name


def test_progress_line_reports_steps_unit_rate_and_eta():
    out = stdio.StringIO()
    p = runner.Progress("case", total_steps=100, unit="strain", unit_per_step=0.01, nodes=1000,
                        every_s=0.0, emit=lambda line: print(line, file=out))
    p(0)
    p(50)
    line = out.getvalue().splitlines()[-1]
    assert "strain 0.5 of 1 (50.0 %)" in line and "step 50/100" in line
    assert "MLUPS" in line and "ETA" in line and "<=" not in line
    bound = runner.Progress("case", total_steps=100, unit="strain", unit_per_step=0.01,
                            every_s=0.0, count="sample", upper_bound=True,
                            emit=lambda line: print(line, file=out))
    bound(0)
    bound(25)
    line = out.getvalue().splitlines()[-1]
    assert "strain 0.25 of at most 1" in line and "sample 25/100" in line and "ETA <= " in line
    assert runner.format_eta(3725) == "1:02:05"


def test_until_ends_the_run_early_and_a_resumed_run_stops_at_the_same_step(tmp_path):
    # The stopping rule sees only the state: killed and resumed, the run stops where it would
    # have stopped uninterrupted, well before its most steps.
    fluid, _ = channel()
    adv = lambda s, n: advance(fluid, s, n, check_every=50)
    stop = lambda s: s.step >= 130
    whole = runner.run_steps(channel()[1], adv, 1000, chunk=20, until=stop)
    assert whole.step == 140  # the first chunk boundary past 130
    ck = tmp_path / "checkpoint.pkl"
    runner.run_steps(channel()[1], adv, 60, chunk=20, checkpoint_path=ck, checkpoint_every_s=0.0,
                     fingerprint="a")
    resumed = runner.run_steps(channel()[1], adv, 1000, chunk=20, checkpoint_path=ck,
                               fingerprint="a", resume=True, until=stop)
    assert resumed.step == 140 and np.array_equal(resumed.f, whole.f)


def test_a_run_killed_after_its_last_checkpoint_resumes_to_the_step_it_stopped_at(tmp_path):
    # The checkpoint of the chunk on which ``until`` fires is written before ``until`` is asked;
    # killed between the two (before the results are written), the resumed run must not go on
    # to its most steps (seen in CI: the shear cell ran 1.5 strains instead of 1.0).
    fluid, _ = channel()
    adv = lambda s, n: advance(fluid, s, n, check_every=50)
    stop = lambda s: s.step >= 130
    ck = tmp_path / "checkpoint.pkl"
    whole = runner.run_steps(channel()[1], adv, 1000, chunk=20, checkpoint_path=ck,
                             checkpoint_every_s=0.0, fingerprint="a", until=stop)
    assert whole.step == 140 and ck.exists()  # the last checkpoint is that of step 140
    resumed = runner.run_steps(channel()[1], adv, 1000, chunk=20, checkpoint_path=ck,
                               fingerprint="a", resume=True, until=stop)
    assert resumed.step == 140 and np.array_equal(resumed.f, whole.f)
