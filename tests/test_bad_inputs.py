"""Bad input of every kind a user meets (case file, command line, file system, workflow config,
case table): each class is answered with one line that names the key, file or path and the fix,
with its documented exit status, and never a traceback.

``python tests/test_bad_inputs.py`` prints the table (class, exit status, message) as Markdown,
from the same entries the tests run (docs/bad-inputs.md holds its output).
"""
import contextlib
import errno
import io as stdio
import os
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest
import yaml

from simulator import cli, outdir, runner
from simulator.scenes.shear_cell import fingerprint
from simulator.scenes.shear_cell.settings import case_from_mapping

ROOT = Path(__file__).resolve().parents[1]
TINY = yaml.safe_load((ROOT / "config/examples/shear_cell_tiny.yaml").read_text())
SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent))


@dataclass(frozen=True)
class Bad:
    name: str                      # the class of mistake
    kind: str                      # case file, command line, file system, workflow, case table
    make: Callable[[Path], list]   # writes what it needs under a folder; returns the arguments
    code: int                      # the exit status
    says: tuple[str, ...]          # what the one line must contain
    patch: Callable | None = None  # a change to the environment (monkeypatch -> None)


def case_file(change: Callable[[dict], None] | None = None, text: str | None = None):
    """A maker of the tiny case file with ``change`` applied (or raw ``text``)."""
    def make(tmp: Path) -> list:
        path = tmp / "case.yaml"
        if text is not None:
            path.write_text(text)
        else:
            data = yaml.safe_load(yaml.safe_dump(TINY))
            change(data)
            path.write_text(yaml.safe_dump(data))
        return ["run", str(path), "--out", str(tmp / "out")]
    return make


def with_args(*extra, scene: str | None = None, before: Callable[[Path], None] | None = None):
    def make(tmp: Path) -> list:
        path = tmp / "case.yaml"
        path.write_text(scene if scene is not None else yaml.safe_dump(TINY))
        if before is not None:
            before(tmp)
        return ["run", str(path), "--out", str(tmp / "out"), *extra]
    return make


def checkpoint_of(fp: str | None):
    """Leave a checkpoint in tmp/out: of the tiny case (None) or with fingerprint ``fp``."""
    def before(tmp: Path) -> None:
        data = dict(TINY)
        data.pop("scene")
        print_ = fingerprint(case_from_mapping(data)) if fp is None else fp
        (tmp / "out").mkdir()
        runner.save_checkpoint(tmp / "out" / outdir.CHECKPOINT,
                               runner.Checkpoint(4, {"x": 1}, print_, where="strain 0.2 of at most 1.5"))
    return before


def workflow(config: dict | None = None, table: str | None = None):
    """A maker of a dry run of the smoke campaign with ``config`` changes or a case ``table``."""
    def make(tmp: Path) -> list:
        conf = yaml.safe_load((ROOT / "config/smoke.yaml").read_text())
        conf["results"] = str(tmp / "results")
        if table is not None:
            (tmp / "cases.tsv").write_text(table)
            conf["cases"] = str(tmp / "cases.tsv")
        conf.update(config or {})
        (tmp / "config.yaml").write_text(yaml.safe_dump(conf))
        return ["snakemake", "-n", "--cores", "1", "--configfile", str(tmp / "config.yaml")]
    return make


def little_space(monkeypatch) -> None:
    """A file system with 1 kB free."""
    monkeypatch.setattr(shutil, "disk_usage",
                        lambda path: shutil._ntuple_diskusage(10**9, 10**9 - 1000, 1000))


def refused_write(errno_code: int):
    """A file system that refuses to create files (as the kernel answers a read-only mount, or
    a folder without write permission, which root, who runs CI, is never refused)."""
    def patch(monkeypatch) -> None:
        def mkstemp(prefix="", dir=None, **_):
            raise OSError(errno_code, os.strerror(errno_code), str(dir))
        monkeypatch.setattr(outdir.tempfile, "mkstemp", mkstemp)
    return patch


HEADER = "group\teta_f\tgamma_dot\tsigma_s\tdensity_ratio\n"


def _set(block, key, value):
    def change(data):
        data.setdefault(block, {})[key] = value
    return change


def _drop(key):
    def change(data):
        data.pop(key)
    return change


TABLE = [
    Bad("scene file missing", "case file", lambda tmp: ["run", str(tmp / "nope.yaml"), "--out", str(tmp)],
        2, ("no such scene file",)),
    Bad("not YAML", "case file", case_file(text="scene: [shear_cell\n"), 2, ("not valid YAML",)),
    Bad("no scene key", "case file", case_file(_drop("scene")), 2, ("missing key 'scene'",)),
    Bad("a campaign config given to check", "case file",
        lambda tmp: ["check", str(shutil.copy(ROOT / "config" / "paper.yaml", tmp / "paper.yaml"))],
        2,
        ("a campaign configuration", "results/paper/cases/CASE/case.yaml", "paper_cases.tsv")),
    Bad("unknown scene kind", "case file", case_file(text="scene: volcano\n"), 2, ("'volcano' is not one of",)),
    Bad("misspelt key", "case file", case_file(_set("physical", "gama_dot", 1.0)), 2,
        ("unknown key 'physical.gama_dot'", "allowed keys", "gamma_dot")),
    Bad("misspelt block", "case file", case_file(_set("resolutions", "d_over_dx", 8.0)), 2,
        ("unknown key 'resolutions'",)),
    Bad("text for a number", "case file", case_file(_set("physical", "eta_f", "water")), 2,
        ("key 'physical.eta_f': expected a number, got 'water'",)),
    Bad("value out of bounds", "case file", case_file(_set("physical", "sigma_s", -50.0)), 2,
        ("key 'physical.sigma_s' must be a finite number > 0",)),
    Bad("value outside its interval", "case file", case_file(_set("material", "restitution", 1.5)), 2,
        ("key 'material.restitution' must lie in (0, 1]",)),
    Bad("unknown choice", "case file", case_file(_set("setup", "drain", "sideways")), 2,
        ("key 'setup.drain' = 'sideways' must be one of",)),
    Bad("gap below one node", "case file", case_file(_set("resolution", "gap_d", 0.05)), 2,
        ("key 'resolution.gap_d'", "keeps a fluid node between touching grains")),
    Bad("run shorter than its parts", "case file", case_file(_set("run", "max_strain", 0.5)), 2,
        ("key 'run.max_strain'", "raise it or shorten those")),
    Bad("former numerics block", "case file", case_file(_set("numerics", "gap_d", 0.25)), 2,
        ("numerics.gap_d -> resolution.gap_d",)),
    Bad("outside the stability window", "case file",
        case_file(lambda d: d["physical"].update(eta_f=1e-3, gamma_dot=20.0)), 2, ("tau_min",)),
    Bad("grains too light", "case file", case_file(_set("physical", "density_ratio", 0.1)), 2,
        ("key 'physical.density_ratio' = 0.1 is below 0.15", "resolution.virtual_mass")),
    Bad("virtual mass too large", "case file", case_file(_set("resolution", "virtual_mass", 2.0)), 2,
        ("key 'resolution.virtual_mass' must lie in [0, 0.5]",)),
    Bad("threads out of range", "command line", with_args("--threads", "0"), 2, ("--threads=0 must be",)),
    Bad("--resume without a checkpoint", "command line", with_args("--resume"), 2,
        ("no checkpoint at", "run without --resume")),
    Bad("--resume on a scene without checkpoints", "command line",
        with_args("--resume", scene="scene: dry_shear\ninertial_number: 0.01\n"), 2, ("cannot resume",)),
    Bad("a folder holding this run's checkpoint", "command line", with_args(before=checkpoint_of(None)),
        2, ("holds this run's checkpoint, at strain 0.2", "--resume", "--force")),
    Bad("--resume of another run's checkpoint", "command line",
        with_args("--resume", before=checkpoint_of("other-0")), 2, ("belongs to another run",)),
    Bad("a corrupt checkpoint", "command line",
        with_args("--resume", before=lambda tmp: ((tmp / "out").mkdir(),
                                                  (tmp / "out" / outdir.CHECKPOINT).write_bytes(b"x"))),
        2, ("cannot be read", "delete it to restart")),
    Bad("movie of a run without snapshots", "command line", lambda tmp: ["movie", str(tmp)], 2,
        ("holds no snapshot", "snapshot_strain")),
    Bad("--out below a file", "file system",
        lambda tmp: (tmp.joinpath("a_file").write_text(""),
                     ["run", str(ROOT / "config/examples/shear_cell_tiny.yaml"), "--out",
                      str(tmp / "a_file" / "out")])[1], 4, ("cannot write", "a_file")),
    Bad("no space for the run", "file system", with_args(), 4, ("MB free", "needs about"),
        little_space),
    Bad("a read-only file system", "file system", with_args(), 4,
        ("cannot write", "/out", "EROFS"), refused_write(errno.EROFS)),
    Bad("a folder without write permission", "file system", with_args(), 4,
        ("cannot write", "/out", "EACCES"), refused_write(errno.EACCES)),
    Bad("unknown config key", "workflow", workflow({"treads": 2}), 2,
        ("unknown config key 'treads'", "allowed keys")),
    Bad("config value of the wrong type", "workflow", workflow({"fit": {"accept_quasi_steady": "maybe"}}),
        2, ("config key 'fit.accept_quasi_steady' = 'maybe': expected a boolean",)),
    Bad("config value below its minimum", "workflow", workflow({"threads": 0}), 2,
        ("config key 'threads': 0 is less than the minimum of 1",)),
    Bad("misspelt setting", "workflow", workflow({"resolution": {"gap": 0.2}}), 2,
        ("unknown key 'resolution.gap'", "gap_d")),
    Bad("gallery case not in the table", "workflow", workflow({"gallery": ["nope"]}), 2,
        ("config key 'gallery': ['nope'] are not cases",)),
    Bad("case table missing", "case table", workflow({"cases": "nope.tsv"}), 2,
        ("case table nope.tsv: no such file (config key 'cases')",)),
    Bad("spaces instead of tabs", "case table",
        workflow(table="group eta_f gamma_dot sigma_s density_ratio\na 0.1 1 50 2.5\n"), 2,
        ("line 1 (header)", "separated by tabs")),
    Bad("text in a number column", "case table", workflow(table=HEADER + "a\t0.1\tfast\t50\t2.5\n"), 2,
        ("line 2, column gamma_dot: 'fast' is not a number",)),
    Bad("a row with a missing field", "case table", workflow(table=HEADER + "a\t0.1\t1\t50\n"), 2,
        ("line 2: 4 field(s), the header has 5",)),
    Bad("a value out of bounds", "case table", workflow(table=HEADER + "# water\na\t-0.1\t1\t50\t2.5\n"), 2,
        ("line 3: key 'eta_f' must be a finite number > 0",)),
    Bad("a case listed twice", "case table",
        workflow(table=HEADER + "a\t0.1\t1\t50\t2.5\nb\t0.1\t1\t50\t2.5\n"), 2, ("line 3: case", "listed twice")),
]


def attempt(bad: Bad, tmp: Path, monkeypatch) -> tuple[int, str]:
    """Run a class of bad input; returns (exit status, standard error). The simulator's own
    command line runs in this process (``cli.main``: an unexpected exception fails the test
    with its traceback), the workflow as a dry run of Snakemake."""
    args = bad.make(tmp)
    if args[0] == "snakemake":
        proc = subprocess.run([SNAKEMAKE, *args[1:]], cwd=ROOT, capture_output=True, text=True,
                              timeout=300, stdin=subprocess.DEVNULL)
        return proc.returncode, proc.stderr
    if bad.patch is not None:
        bad.patch(monkeypatch)
    err = stdio.StringIO()
    with contextlib.redirect_stderr(err):
        code = cli.main(args)
    return code, err.getvalue()


@pytest.mark.parametrize("bad", TABLE, ids=[b.name for b in TABLE])
def test_bad_input_is_answered_with_one_line_and_its_exit_status(bad, tmp_path, monkeypatch):
    if bad.kind in ("workflow", "case table") and SNAKEMAKE is None:
        pytest.skip("snakemake not installed")
    code, err = attempt(bad, tmp_path, monkeypatch)
    assert code == bad.code, err
    assert "Traceback" not in err and "File \"" not in err, err
    lines = err.strip().splitlines()  # progress lines may come first; the answer is the last
    answers = [line for line in lines if line.startswith(("refused: ", "error: "))]
    assert answers == lines[-1:], err  # one line, and nothing after it
    for fragment in bad.says:
        assert fragment in err, (fragment, err)
    assert not any(tmp_path.glob("out/*.nc"))  # nothing that looks like a result


def test_the_table_covers_at_least_twenty_classes_of_every_kind():
    kinds = {b.kind for b in TABLE}
    assert len(TABLE) >= 20 and kinds == {"case file", "command line", "file system", "workflow",
                                          "case table"}
    assert len({b.name for b in TABLE}) == len(TABLE)


def test_the_documented_table_lists_every_class():
    documented = (ROOT / "docs/bad-inputs.md").read_text()
    missing = [b.name for b in TABLE if f"| {b.kind} | {b.name} | {b.code} |" not in documented]
    assert not missing, f"rerun `python tests/test_bad_inputs.py > docs/bad-inputs.md`: {missing}"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_exits_4_naming_it(tmp_path):
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    try:
        proc = subprocess.run([sys.executable, "-m", "simulator", "run",
                               str(ROOT / "config/examples/shear_cell_tiny.yaml"), "--out", str(out)],
                              capture_output=True, text=True, timeout=300)
    finally:
        out.chmod(0o755)
    assert proc.returncode == 4 and str(out) in proc.stderr and "Traceback" not in proc.stderr


DOC_HEADER = """# Bad input and its answers

Every class of mistake a user meets, with the exit status and the one line the simulator or the
workflow answers (`TMP` stands for the folder the test used). Generated from the entries that
`tests/test_bad_inputs.py` runs, each of them a test: `python tests/test_bad_inputs.py >
docs/bad-inputs.md` rewrites this page. Exit statuses: 0 done, 2 refused (bad input; nothing
was run or written), 3 stopped by a run-time guard, 4 a file-system problem (the path and the
errno are named), 130 and 143 interrupted by SIGINT and SIGTERM (a checkpoint was kept: rerun
the same command with `--resume`). `python -m simulator --help` lists them too.
"""

if __name__ == "__main__":
    import tempfile
    print(DOC_HEADER)
    print("| kind | class | exit | message |\n|---|---|---|---|")
    for bad in TABLE:
        with tempfile.TemporaryDirectory() as d, pytest.MonkeyPatch.context() as mp:
            code, err = attempt(bad, Path(d), mp)
            line = [x for x in err.strip().splitlines() if not x.startswith("Config file")][-1]
            line = line.replace(d, "TMP").replace("|", "\\|")
            print(f"| {bad.kind} | {bad.name} | {code} | {line} |")
