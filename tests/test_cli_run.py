"""`python -m simulator run`: refusals exit with code 2, name the problem, and write nothing."""
import json
import subprocess
import sys


def run(*args):
    return subprocess.run([sys.executable, "-m", "simulator", "run", *args], capture_output=True, text=True)


def test_broken_scene_is_refused_and_writes_nothing(tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("scene: dry_shear\nsigma_s: 0\ninertial_number: 0.01\n")
    out = tmp_path / "out"
    proc = run(str(scene), "--out", str(out))
    assert proc.returncode == 2
    assert "refused:" in proc.stderr and "sigma_s" in proc.stderr
    assert not out.exists()


def test_unknown_scene_kind_and_bad_threads_are_refused(tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("scene: volcano\n")
    proc = run(str(scene), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "volcano" in proc.stderr
    scene.write_text("scene: dry_shear\ninertial_number: 0.01\n")
    proc = run(str(scene), "--out", str(tmp_path / "o"), "--threads", "0")
    assert proc.returncode == 2 and "--threads=0" in proc.stderr


def test_resume_of_a_scene_without_checkpoints_is_refused(tmp_path):
    scene = tmp_path / "scene.yaml"
    scene.write_text("scene: dry_shear\ninertial_number: 0.01\n")
    proc = run(str(scene), "--out", str(tmp_path / "o"), "--resume")
    assert proc.returncode == 2 and "cannot resume" in proc.stderr


def test_missing_scene_file_is_refused_cleanly(tmp_path):
    proc = run(str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2 and "no such scene file" in proc.stderr and "Traceback" not in proc.stderr


def test_a_run_stopped_by_the_grain_guard_is_a_failed_case_not_a_crash(tmp_path, monkeypatch):
    # seen in the convergence study: a grain outran the Mach guard; the job must record it
    from simulator import cli
    from simulator.coupling.step import GrainInstabilityError

    def unstable(*args, **kwargs):
        raise GrainInstabilityError("grain 114 unstable at lattice step 15427")

    monkeypatch.setattr(cli, "run_scene", unstable)
    record = cli.simulate_job(tmp_path / "case.yaml", tmp_path / "out", tmp_path / "status.json",
                              tmp_path / "log.txt")
    assert record["status"] == "failed" and "grain 114" in record["message"]
    assert json.loads((tmp_path / "status.json").read_text())["status"] == "failed"
