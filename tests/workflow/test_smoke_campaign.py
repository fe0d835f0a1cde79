"""The smoke campaign through Snakemake, end to end: simulate, aggregate, fit, report; then
rerunning one case plans only that case and what depends on it."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr
import yaml

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = shutil.which("snakemake", path=str(Path(sys.executable).parent))
pytestmark = pytest.mark.skipif(SNAKEMAKE is None, reason="snakemake not installed")


def snakemake(*args):
    return subprocess.run([SNAKEMAKE, *args], cwd=ROOT, capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    root = tmp_path_factory.mktemp("smoke")
    conf = yaml.safe_load((ROOT / "config/smoke.yaml").read_text())
    conf["results"] = str(root / "results")
    cfg = root / "smoke.yaml"
    cfg.write_text(yaml.safe_dump(conf))
    proc = snakemake("--cores", "2", "--configfile", str(cfg))
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return root, cfg


def test_chain_produces_campaign_fits_and_report(smoke):
    root, _ = smoke
    res = root / "results"
    campaign = xr.open_dataset(res / "campaign.nc")
    assert campaign.sizes["case"] == 6
    assert {"eta_f", "gamma_dot_imposed", "sigma_s", "density_ratio", "group"} <= set(campaign.coords)
    assert campaign["mu"].attrs["units"] == "1" and campaign["sigma_n"].attrs["units"] == "Pa"
    assert (res / "fits.nc").exists()
    for name in ("fig2_control_parameters.png", "fig3_collapse.png", "constants.csv", "cost.csv",
                 "failures.csv"):
        assert (res / "report" / name).stat().st_size > 0
    statuses = [json.loads(p.read_text()) for p in (res / "cases").glob("*/status.json")]
    assert len(statuses) == 6 and all(s["status"] == "ok" for s in statuses)


def test_rerunning_one_case_touches_only_it_and_its_consumers(smoke):
    root, cfg = smoke
    replicated = set(yaml.safe_load(cfg.read_text())["replicates"]["cases"])
    for status in sorted((root / "results" / "cases").glob("*/status.json")):
        proc = snakemake("-n", "--cores", "2", "--configfile", str(cfg), "--forcerun", str(status),
                         "--quiet", "rules")
        assert proc.returncode == 0, proc.stderr
        counts = {line.split()[0]: int(line.split()[1]) for line in proc.stdout.splitlines()
                  if len(line.split()) == 2 and line.split()[1].isdigit()}
        # a replicated case also feeds the run-to-run scatter, and through it the fits
        scatter = {"scatter": 1} if status.parent.name in replicated else {}
        assert counts == {"simulate": 1, "aggregate": 1, "fit": 1, "report": 1, "all": 1,
                          **scatter, "total": 5 + len(scatter)}, status.parent.name


def test_html_report_renders_the_registered_figures(smoke):
    root, cfg = smoke
    html = root / "report.html"
    proc = snakemake("--configfile", str(cfg), "--report", str(html))
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = html.read_text(errors="ignore")
    assert html.stat().st_size > 10_000 and "fig3_collapse" in text and "Rheology" in text
