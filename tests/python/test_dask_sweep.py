"""examples/dask_sweep.py on a LocalCluster of 2 workers gives the same summary and the same case files
as `slosh sweep` of the same sweep file (linear method, 2 records × 2 fills, 5 s)."""

import csv
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "examples"))

import dask_sweep  # noqa: E402

SWEEP = """output = "out"
[scene]
wall_points = 24
[records]
KOBE = {{ path = "{records}/KOBE_SHI000.csv" }}
NORTHR = {{ path = "{records}/NORTHR_RRS228.csv", scales = [0.5] }}
[methods]
linear = {{ method = "linear" }}
[[matrix]]
fills = [2.0, 2.85]
duration = 5.0
"""

# The only columns that differ between two runs of the same cases.
RUN_DEPENDENT = {"wall_time_s", "reused"}


def slosh_binary():
    cargo = os.environ.get("CARGO", "cargo")
    subprocess.run([cargo, "build", "-q", "--release", "--bin", "slosh"], cwd=ROOT, check=True)
    return str(ROOT / "target" / "release" / "slosh")


def summary(path):
    with open(path, newline="") as f:
        return [{k: v for k, v in row.items() if k not in RUN_DEPENDENT} for row in csv.DictReader(f)]


def test_dask_sweep_equals_the_local_sweep(tmp_path):
    slosh = slosh_binary()
    for name in ("local", "dask"):
        (tmp_path / name).mkdir()
        (tmp_path / name / "sweep.toml").write_text(SWEEP.format(records=ROOT / "records"))
    subprocess.run([slosh, "sweep", str(tmp_path / "local" / "sweep.toml"), "--quiet"], check=True)
    assert dask_sweep.main([str(tmp_path / "dask" / "sweep.toml"), "--workers", "2", "--slosh", slosh]) == 0

    local = summary(tmp_path / "local" / "out" / "sweep_summary.csv")
    dask = summary(tmp_path / "dask" / "out" / "sweep_summary.csv")
    assert len(local) == 4 and all(row["status"] == "ok" for row in local)
    assert float(local[0]["dominant_amplitude_left_m"]) > 0
    assert dask == local
    files = sorted(f for f in (tmp_path / "local" / "out").glob("*.csv") if not f.name.endswith("_summary.csv"))
    assert len(files) == 4
    for f in files:
        assert (tmp_path / "dask" / "out" / f.name).read_bytes() == f.read_bytes(), f.name

    # A second run finds every case file and submits nothing.
    assert dask_sweep.main([str(tmp_path / "dask" / "sweep.toml"), "--slosh", slosh]) == 0
    assert summary(tmp_path / "dask" / "out" / "sweep_summary.csv") == local


FAILING = """output = "out"
[records]
KOBE = {{ path = "{records}/KOBE_SHI000.csv" }}
[methods]
linear = {{ method = "linear" }}
seed = {{ method = "seed", nx = [20], scene = {{ sph = {{ time_step = "adaptive", cfl = 2 }} }} }}
[[matrix]]
fills = [2.0]
duration = 1.0
"""


def test_a_case_failing_on_a_worker_fails_the_sweep(tmp_path, capsys):
    """The seed scheme at CFL 2 blows up within 0.1 s at nx = 20: exit 3, as `slosh sweep` gives, the
    failure reported, and the linear case beside it written."""
    (tmp_path / "sweep.toml").write_text(FAILING.format(records=ROOT / "records"))
    assert dask_sweep.main([str(tmp_path / "sweep.toml"), "--workers", "2", "--slosh", slosh_binary()]) == 3
    assert "failed KOBE_x1_H2_seed_nx20" in capsys.readouterr().err
    rows = summary(tmp_path / "out" / "sweep_summary.csv")
    assert [row["status"] for row in rows if row["method"] == "linear"] == ["ok"]
