"""Fault injection: a shear-cell run stopped by SIGINT, SIGTERM or SIGKILL at random samples and
resumed each time ends bitwise equal to an uninterrupted run; folders that hold another run, a
stale failure, a read-only or full disk are answered with one line and the right exit code."""
import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml

from simulator import cli, io, outdir
from simulator.scenes.shear_cell.settings import case_from_mapping

from .tiny import run, steps_checkpointed, write_case

EXIT = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}
#: steady.nc variables that measure the run's cost, not its physics (they differ between runs)
COSTS = ("wall_time", "mlups")


def start(case, out, *extra):
    return subprocess.Popen([sys.executable, "-m", "simulator", "run", str(case), "--out", str(out),
                             "--checkpoint-every", "0", *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def stop_at(proc, checkpoint, samples: int, signum: int) -> str:
    """Wait until the checkpoint holds ``samples`` samples, freeze the run (so it cannot finish
    while the signal is sent), send ``signum`` and let it go on; returns its standard error."""
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None and steps_checkpointed(checkpoint) < samples:
        time.sleep(0.002)
    proc.send_signal(signal.SIGSTOP)
    if proc.poll() is not None:
        pytest.fail(f"the run ended before sample {samples}: {proc.stderr.read()[-500:]}")
    proc.send_signal(signum)
    proc.send_signal(signal.SIGCONT)
    _, err = proc.communicate(timeout=120)
    return err


def interrupt_and_resume(case, out, kills):
    """Run ``case`` into ``out``, stopped by each (signal, sample) of ``kills`` in turn and
    resumed after each; returns the stderr of each stop. Checks what every stop leaves."""
    ck = out / outdir.CHECKPOINT
    errs = []
    for k, (signum, samples) in enumerate(kills):
        proc = start(case, out, *(["--resume"] if k else []))
        # a stop lands a sample or more past its point: each run must add one of its own
        err = stop_at(proc, ck, max(samples, steps_checkpointed(ck) + 1), signum)
        assert proc.returncode == EXIT[signum], err
        assert steps_checkpointed(ck) >= samples
        assert not any((out / name).exists() for name in ("steady.nc", "timeseries.nc", "run.json"))
        if signum != signal.SIGKILL:
            name = signal.Signals(signum).name
            last = err.strip().splitlines()[-1]
            assert last.startswith(f"interrupted by {name} at strain ") and "--resume" in last, err
            assert "Traceback" not in err
        errs.append(err)
    resumed = run(case, "--out", out, "--resume")
    assert resumed.returncode == 0, resumed.stderr
    assert sorted(p.name for p in out.iterdir()) == ["run.json", "snapshot.nc", "steady.nc",
                                                     "timeseries.nc"]  # no temporaries left
    return errs


def assert_same_results(reference_out, out):
    for name in ("timeseries.nc", "steady.nc"):
        with xr.open_dataset(reference_out / name) as a, xr.open_dataset(out / name) as b:
            for var in a.data_vars:
                if name == "steady.nc" and var in COSTS:
                    continue
                np.testing.assert_array_equal(a[var].values, b[var].values, err_msg=f"{name}:{var}")


def assert_segments(out, kills):
    record = json.loads((out / "run.json").read_text())
    segments = record["segments"]
    ended = [{signal.SIGKILL: "checkpoint"}.get(s, signal.Signals(s).name) for s, _ in kills]
    assert [seg["ended"] for seg in segments] == [*ended, "done"]
    assert segments[0]["samples_from"] == 0
    for before, after in zip(segments, segments[1:]):
        assert after["samples_from"] == before["samples_to"]  # no sample counted twice or lost
    assert record["wall_time"] == pytest.approx(sum(seg["wall_s"] for seg in segments))
    assert all(seg["wall_s"] >= seg["stepping_s"] > 0 for seg in segments[:-1])
    return record


def random_kills(seed: int, per_signal: int, most_sample: int):
    """``per_signal`` stops of each signal in a random order at distinct random samples in
    [1, most_sample], increasing (each resumed run goes further)."""
    rng = np.random.default_rng(seed)
    signals = rng.permutation([signal.SIGINT, signal.SIGTERM, signal.SIGKILL] * per_signal)
    samples = np.sort(rng.choice(np.arange(1, most_sample + 1), size=len(signals), replace=False))
    return [(int(s), int(k)) for s, k in zip(signals, samples)]


def test_stopped_by_each_signal_and_resumed_the_run_ends_bitwise_equal(reference, tmp_path):
    # the tiny case checks for steady state from sample 20 on: stops at samples 1-16 all fall
    # inside the run
    kills = random_kills(seed=1, per_signal=1, most_sample=16)
    case = write_case(tmp_path / "case.yaml")
    interrupt_and_resume(case, tmp_path / "out", kills)
    assert_same_results(reference / "out", tmp_path / "out")
    record = assert_segments(tmp_path / "out", kills)
    reference_record = json.loads((reference / "out" / "run.json").read_text())
    assert record["lbm_steps"] == reference_record["lbm_steps"]  # steps add up over segments
    assert not (tmp_path / "out" / outdir.CHECKPOINT).exists()


@pytest.mark.slow
def test_stopped_five_times_by_each_signal_the_run_ends_bitwise_equal(tmp_path):
    # 15 stops at random samples of a run of 50-75 samples (sample_strain 0.02), then the
    # uninterrupted run of the same case
    case = write_case(tmp_path / "case.yaml", sample_strain=0.02)
    whole = run(case, "--out", tmp_path / "whole")
    assert whole.returncode == 0, whole.stderr
    kills = random_kills(seed=2, per_signal=5, most_sample=45)
    interrupt_and_resume(case, tmp_path / "out", kills)
    assert_same_results(tmp_path / "whole", tmp_path / "out")
    assert_segments(tmp_path / "out", kills)


def test_a_signal_while_building_exits_at_once_and_leaves_nothing(tmp_path):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "out"
    proc = start(case, out)
    deadline = time.time() + 60
    while time.time() < deadline and not out.exists():  # the folder is made before the build
        time.sleep(0.002)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted by SIGINT before the run kept a checkpoint" in err and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_a_folder_holding_a_checkpoint_is_refused_without_resume_or_force(tmp_path):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "out"
    proc = start(case, out)
    stop_at(proc, out / outdir.CHECKPOINT, 3, signal.SIGTERM)
    assert proc.returncode == 143
    again = run(case, "--out", out)
    assert again.returncode == 2 and "holds this run's checkpoint" in again.stderr
    assert "--resume" in again.stderr and steps_checkpointed(out / outdir.CHECKPOINT) >= 3
    other = write_case(tmp_path / "other.yaml", physical={"eta_f": 0.2})
    refused = run(other, "--out", out)
    assert refused.returncode == 2 and "another run" in refused.stderr and "--force" in refused.stderr
    resumed = run(other, "--out", out, "--resume")
    assert resumed.returncode == 2 and "belongs to another run" in resumed.stderr
    forced = run(other, "--out", out, "--force")
    assert forced.returncode == 0, forced.stderr
    assert "--force: deleted the checkpoint of another run" in forced.stderr
    with xr.open_dataset(out / "steady.nc") as ds:
        assert ds.attrs["eta_f"] == 0.2


def test_a_fresh_run_clears_a_previous_runs_outputs_and_success_removes_a_stale_failure(tmp_path):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "out"
    out.mkdir()
    (out / "failure.json").write_text('{"case": "an earlier case"}')
    (out / "steady.nc").write_text("an older result")
    (out / "notes.txt").write_text("the user's")
    proc = run(case, "--out", out)
    assert proc.returncode == 0, proc.stderr
    assert "removed the outputs of a previous run (steady.nc, failure.json)" in proc.stderr
    assert not (out / "failure.json").exists() and (out / "notes.txt").exists()
    with xr.open_dataset(out / "steady.nc") as ds:
        assert ds.attrs["case_hash"] == io.case_hash(yaml_mapping(case))


def yaml_mapping(path):
    data = yaml.safe_load(path.read_text())
    data.pop("scene")
    return case_from_mapping(data).to_mapping()


def test_an_out_folder_that_cannot_be_made_is_refused_before_the_build(tmp_path):
    case = write_case(tmp_path / "case.yaml")
    (tmp_path / "a_file").write_text("")
    t0 = time.perf_counter()
    proc = run(case, "--out", tmp_path / "a_file" / "out")
    assert proc.returncode == 4 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines()[-1].startswith(f"error: cannot write {tmp_path / 'a_file'}")
    assert "compacting" not in proc.stderr  # found before anything ran
    assert time.perf_counter() - t0 < 60


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_out_folder_is_refused_before_the_build(tmp_path):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        proc = run(case, "--out", out)
    finally:
        out.chmod(0o755)
    assert proc.returncode == 4 and "Permission denied" in proc.stderr and str(out) in proc.stderr
    assert "compacting" not in proc.stderr and "Traceback" not in proc.stderr


def test_too_little_free_space_is_refused_before_the_first_step(tmp_path, monkeypatch, capsys):
    case = write_case(tmp_path / "case.yaml")
    monkeypatch.setattr(shutil, "disk_usage", lambda path: shutil._ntuple_diskusage(10**9, 10**9 - 1000, 1000))
    rc = cli.main(["run", str(case), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert rc == 4 and "MB free" in err and "needs about" in err and str(tmp_path / "out") in err
    assert not (tmp_path / "out" / outdir.CHECKPOINT).exists()


def test_a_full_disk_while_writing_the_results_leaves_none_and_keeps_the_checkpoint(
        reference, tmp_path, monkeypatch, capsys):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "out"
    real = io.write_netcdf

    def full_at_steady(ds, path, *args, **kwargs):
        if path.name == "steady.nc":
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(ds, path, *args, **kwargs)

    monkeypatch.setattr(io, "write_netcdf", full_at_steady)
    rc = cli.main(["run", str(case), "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 4 and f"cannot write {out / 'steady.nc'}: No space left on device (ENOSPC)" in err
    assert sorted(p.name for p in out.iterdir()) == [outdir.CHECKPOINT]  # no partial results
    monkeypatch.setattr(io, "write_netcdf", real)
    assert cli.main(["run", str(case), "--out", str(out), "--resume"]) == 0
    assert_same_results(reference / "out", out)


def test_a_workflow_job_resumes_its_cases_checkpoint_and_starts_over_on_anothers(reference, tmp_path):
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "case"
    proc = start(case, out)
    stop_at(proc, out / outdir.CHECKPOINT, 3, signal.SIGTERM)  # as SLURM at a time limit
    log = tmp_path / "log.txt"
    record = cli.simulate_job(str(case), str(out), str(tmp_path / "status.json"), str(log))
    assert record["status"] == "ok"
    assert "resuming from the checkpoint at strain" in log.read_text()
    assert_same_results(reference / "out", out)
    other = write_case(tmp_path / "other.yaml", physical={"eta_f": 0.2})
    proc = start(other, tmp_path / "other")
    stop_at(proc, tmp_path / "other" / outdir.CHECKPOINT, 3, signal.SIGTERM)
    record = cli.simulate_job(str(case), str(tmp_path / "other"), str(tmp_path / "s2.json"),
                              str(tmp_path / "log2.txt"))
    text = (tmp_path / "log2.txt").read_text()
    assert record["status"] == "ok" and "belongs to another case or version" in text
    assert "--force: deleted the checkpoint of another run" in text
    assert_same_results(reference / "out", tmp_path / "other")


def test_a_job_retried_after_its_results_were_written_keeps_them_and_reruns_what_is_not_its(
        reference, tmp_path):
    # a job killed at its time limit just after the results were written (before its status):
    # the retry must not run the case again, or a limit that falls at the end never ends
    case = write_case(tmp_path / "case.yaml")
    out = tmp_path / "case"
    shutil.copytree(reference / "out", out)
    written = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    record = cli.simulate_job(str(case), str(out), str(tmp_path / "s1.json"), str(tmp_path / "log1.txt"))
    assert record["status"] == "ok" and "kept the complete results" in (tmp_path / "log1.txt").read_text()
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == written  # nothing rewritten
    # results of another case or version, or an incomplete set, are run again
    run_record = json.loads((out / "run.json").read_text())
    io.write_json({**run_record, "fingerprint": f"{run_record['case_hash']}-0.0.0"}, out / "run.json")
    for k, changed in enumerate(("another version", "a result gone")):
        log = tmp_path / f"log{k + 2}.txt"
        record = cli.simulate_job(str(case), str(out), str(tmp_path / f"s{k + 2}.json"), str(log))
        assert record["status"] == "ok" and "fresh start" in log.read_text(), changed
        assert_same_results(reference / "out", out)
        (out / "steady.nc").unlink()


@pytest.mark.parametrize("error,code", [
    (lambda: cli.interrupt.Interrupted(signal.SIGTERM, "interrupted by SIGTERM at strain 0.3"), 143),
    (lambda: OSError(errno.EROFS, "Read-only file system", "/results/cases/x"), 4)])
def test_an_interrupted_or_unwritable_job_writes_no_status_and_exits_with_its_code(
        tmp_path, monkeypatch, error, code):
    case = write_case(tmp_path / "case.yaml")

    def stopped(*args, **kwargs):
        raise error()

    monkeypatch.setattr(cli, "run_loaded", stopped)
    with pytest.raises(SystemExit) as exit_:
        cli.simulate_job(str(case), str(tmp_path / "out"), str(tmp_path / "status.json"),
                         str(tmp_path / "log.txt"))
    assert exit_.value.code == code and not (tmp_path / "status.json").exists()
    last = (tmp_path / "log.txt").read_text().strip().splitlines()[-1]
    assert last.startswith("interrupted: interrupted by SIGTERM" if code == 143 else
                           "error: cannot write /results/cases/x: Read-only file system (EROFS)")
