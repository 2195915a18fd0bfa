"""Fixtures for the FMU tests: the packaged tank FMU and the Rust library's reference runs.

The FMU is taken from $SLOSH_FMU if set (e.g. the output of `slosh fmu`), otherwise built and packaged
with `slosh fmu`. References come from the library itself, through
`cargo run -p slosh_tank --example held_input_run`.
"""

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CARGO = os.environ.get("CARGO", "cargo")


def cargo_run(*args):
    result = subprocess.run(
        [CARGO, "run", "-q", "--release", "-p", "slosh_tank", "--example", *args], cwd=ROOT, capture_output=True, text=True
    )
    if result.returncode != 0:
        raise RuntimeError(f"cargo run --example {args[0]} failed:\n{result.stderr}")
    return result.stdout


def packaged(tmp_path_factory, name):
    """The FMU `name` (slosh_tank.fmu, slosh_support.fmu) as `slosh fmu` packages it, in a scratch folder."""
    out = tmp_path_factory.mktemp("fmu")
    result = subprocess.run(
        [CARGO, "run", "-q", "--release", "--", "fmu", "--out", str(out)], cwd=ROOT, capture_output=True, text=True
    )
    if result.returncode != 0:
        raise RuntimeError(f"slosh fmu failed:\n{result.stderr}")
    return next(p for p in result.stdout.split() if p.endswith(name))


@pytest.fixture(scope="session")
def fmu_path(tmp_path_factory):
    given = os.environ.get("SLOSH_FMU")
    if given:
        return str(Path(given).resolve())
    return packaged(tmp_path_factory, "slosh_tank.fmu")


@pytest.fixture(scope="session")
def support_fmu(tmp_path_factory):
    """The support FMU, packaged by `slosh fmu` (the tank FMU's fixture is `fmu_path`)."""
    return packaged(tmp_path_factory, "slosh_support.fmu")


@pytest.fixture(scope="session")
def library_run(tmp_path_factory):
    """library_run(scene, t, a) -> structured array of the library's outputs at every t[k], with
    a[k] held over [t[k], t[k+1]] (the input semantics of simulate_fmu without input derivatives)."""
    folder = tmp_path_factory.mktemp("reference")

    def run(scene, t, a):
        scene_file = folder / "scene.json"
        scene_file.write_text(json.dumps(scene))
        input_file = folder / "input.csv"
        input_file.write_text("t,a_x\n" + "".join(f"{float(ti)!r},{float(ai)!r}\n" for ti, ai in zip(t, a)))
        text = cargo_run("held_input_run", "--", str(scene_file), str(input_file))
        lines = text.strip().splitlines()
        names = lines[0].split(",")
        rows = [tuple(float(v) for v in line.split(",")) for line in lines[1:]]
        return np.array(rows, dtype=[(n, np.float64) for n in names])

    return run
