"""Run a slosh sweep's cases on a dask.distributed cluster, then write the sweep's summary.

    python examples/dask_sweep.py examples/paper_study.toml                      # LocalCluster
    python examples/dask_sweep.py SWEEP.toml --scheduler tcp://host:8786          # an existing cluster

The case matrix comes from `slosh sweep SWEEP.toml --list` (one JSON object per case: its scene,
record, scale, duration and file names), so the expansion, the file names and the figures stay in
one place, the Rust sweep. Each case is one task: a worker runs `slosh run --scene … --out …
--quiet --threads 1` into a temporary folder and returns the CSV text and its wall time; the client
writes them (temp file + rename) where `slosh sweep` keeps that case's results. Cases whose file is
already there are not submitted, so an interrupted run resumes. Finally `slosh sweep SWEEP.toml
--max-cases 0` reads every case file and writes the summary, with the same figures as a local
`slosh sweep` of the same file (the time histories are bitwise the same: `slosh run` and the sweep
step the models identically).

On a cluster of several machines every worker needs the `slosh` binary (`--slosh`) and the record
files at the same absolute paths as the client (a shared file system or the same checkout).
"""

import argparse
import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dask.distributed import Client, LocalCluster, as_completed

ROOT = Path(__file__).resolve().parents[1]


def default_slosh():
    built = ROOT / "target" / "release" / "slosh"
    return str(built) if built.exists() else shutil.which("slosh")


def list_cases(slosh, sweep_file):
    """The sweep's cases, as `slosh sweep --list` describes them (paths made absolute)."""
    result = subprocess.run([slosh, "sweep", str(sweep_file), "--list"], capture_output=True, text=True)
    if result.returncode != 0:
        raise SystemExit(f"slosh sweep --list failed:\n{result.stderr}")
    cases = [json.loads(line) for line in result.stdout.splitlines() if line.strip()]
    for case in cases:
        for key in ("file", "meta_file", "record"):
            case[key] = os.path.abspath(case[key])
    return cases


def run_case(slosh, case):
    """On a worker: one case with `slosh run`. Returns (key, csv text or None, wall time [s], error)."""
    with tempfile.TemporaryDirectory(prefix="slosh-case-") as tmp:
        scene = Path(tmp) / "scene.json"
        scene.write_text(json.dumps(case["scene"]))
        out = Path(tmp) / "case.csv"
        command = [
            slosh, "run", "--scene", str(scene), "--record", case["record"],
            "--scale", repr(case["scale"]), "--duration", repr(case["duration"]),
            "--output-interval", repr(case["output_interval"]), "--out", str(out), "--quiet", "--threads", "1",
        ]
        if case["units"]:
            command += ["--units", case["units"]]
        start = time.perf_counter()
        result = subprocess.run(command, capture_output=True, text=True)
        wall = time.perf_counter() - start
        if result.returncode != 0:
            return case["key"], None, wall, result.stderr.strip()
        return case["key"], out.read_text(), wall, None


def write_atomically(path, text):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path, help="sweep file (TOML), as for `slosh sweep`")
    parser.add_argument("--scheduler", help="address of a running dask scheduler [default: a LocalCluster]")
    parser.add_argument("--workers", type=int, default=os.cpu_count(), help="LocalCluster workers [default: cores]")
    parser.add_argument("--slosh", default=default_slosh(), help="the slosh binary [default: target/release/slosh]")
    parser.add_argument("--summary", type=Path, help="summary table [default: that of `slosh sweep`]")
    args = parser.parse_args(argv)
    if not args.slosh:
        raise SystemExit("no slosh binary: build it (cargo build --release) or pass --slosh")

    cases = list_cases(args.slosh, args.sweep)
    todo = [c for c in cases if c["error"] is None and not Path(c["file"]).exists()]
    by_key = {c["key"]: c for c in todo}
    failures = []
    if todo:
        with contextlib.ExitStack() as stack:
            if args.scheduler:
                client = stack.enter_context(Client(args.scheduler))
            else:
                cluster = stack.enter_context(LocalCluster(n_workers=args.workers, threads_per_worker=1))
                client = stack.enter_context(Client(cluster))
            futures = [client.submit(run_case, args.slosh, c, key=f"slosh-{c['key']}", pure=False) for c in todo]
            for done, (key, text, wall, error) in enumerate(f.result() for f in as_completed(futures)):
                case = by_key[key]
                if error is None:
                    # The meta file first: a case file under its final name is a complete case.
                    write_atomically(case["meta_file"], json.dumps({"wall_time_s": wall}))
                    write_atomically(case["file"], text)
                else:
                    failures.append((key, error))
                print(f"[{done + 1}/{len(todo)}] {key}: {'ok' if error is None else 'failed'} ({wall:.1f} s)",
                      file=sys.stderr)
    command = [args.slosh, "sweep", str(args.sweep), "--max-cases", "0"]
    if args.summary:
        command += ["--summary", str(args.summary)]
    result = subprocess.run(command, capture_output=True, text=True)
    sys.stdout.write(result.stdout)
    sys.stderr.write(result.stderr)
    for key, error in failures:
        print(f"failed {key}: {error}", file=sys.stderr)
    # As `slosh sweep`: 3 when cases failed (here on a worker, which the summary lists as not run).
    return result.returncode or (3 if failures else 0)


if __name__ == "__main__":
    sys.exit(main())
