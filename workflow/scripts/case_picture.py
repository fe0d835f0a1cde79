import json
from pathlib import Path

from simulator.analysis.pictures import picture, placeholder

status = json.loads(Path(snakemake.input[0]).read_text())
snap = Path(snakemake.input[0]).with_name("snapshot.nc")
if status["status"] == "ok" and snap.exists():
    picture(snap, snakemake.output[0])
else:
    placeholder(f"{status['case']}: {status['status']}, no snapshot\n{status['message'][:200]}",
                snakemake.output[0])
