"""The master (`slosh cosim`) against fmpy, FMU by FMU, on the behaviours the FMI 2.0 standard and the
FMI cross-check rules describe. Each FMU is built here with pythonfmu (tests/python/models/), run by
the master's one-FMU shortcut with an input file in the cross-check format, and by fmpy's
simulate_fmu with the same file (fmpy.util.read_csv); the two results must be bitwise equal.

Input values are chosen so that linear interpolation is exact in binary floating point (segments of
0.5 s, points on a grid of 0.25 s): any correct reading of the cross-check rules gives the same bits,
however it writes the interpolation.
"""

import os
import subprocess
import sys
import sysconfig
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import fmpy_coupled  # noqa: E402

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

ROOT = Path(__file__).resolve().parents[2]
MODELS = Path(__file__).resolve().parent / "models"
CARGO = os.environ.get("CARGO", "cargo")


@pytest.fixture(scope="session")
def build(tmp_path_factory):
    """build(name) -> path of the FMU built with pythonfmu from models/<name>.py (once per session)."""
    from pythonfmu.builder import FmuBuilder

    built = {}

    def fmu(name):
        if name not in built:
            folder = tmp_path_factory.mktemp(name)
            built[name] = FmuBuilder.build_FMU(MODELS / f"{name}.py", dest=folder)
        return built[name]

    return fmu


def libpython():
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY")
    path = Path(sysconfig.get_config_var("LIBDIR")) / name
    if not path.exists():
        pytest.skip(f"this interpreter has no shared libpython ({path}) for the pythonfmu FMU to use")
    return str(path)


def master(fmu, tmp_path, stop=None, step=None, input=None, params=()):
    """Runs `slosh cosim FMU` (or a system file, `stop` None) and returns (its result as fmpy reads a
    cross-check CSV, stderr)."""
    out = tmp_path / "master.csv"
    args = [str(fmu), "--out", str(out), "--quiet"]
    if stop is not None:
        args += ["--stop", str(stop), "--step", str(step)]
    if input is not None:
        args += ["--input", str(input)]
    for p in params:
        args += ["--param", p]
    env = dict(os.environ, LD_PRELOAD=libpython())
    run = subprocess.run([CARGO, "run", "-q", "--release", "--", "cosim", *args], cwd=ROOT, capture_output=True,
                         text=True, env=env)
    assert run.returncode == 0, f"slosh cosim {' '.join(args)} failed:\n{run.stdout}\n{run.stderr}"
    return read_csv(out), run.stderr


def reference(fmu, stop, step, input=None, start_values=None):
    """fmpy's simulate_fmu on the same grid, with the same input file."""
    signals = read_csv(input) if input is not None else None
    return simulate_fmu(str(fmu), stop_time=stop, step_size=step, output_interval=step, input=signals,
                        start_values=start_values or {})


def assert_same(ours, theirs):
    """Same columns (by name), same rows, bitwise the same values."""
    assert sorted(ours.dtype.names) == sorted(theirs.dtype.names)
    assert len(ours) == len(theirs), (ours["time"], theirs["time"])
    for name in theirs.dtype.names:
        a, b = ours[name].astype(np.float64), theirs[name].astype(np.float64)
        assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), (name, a, b)


def write_input(path, header, rows):
    path.write_text(",".join(f'"{h}"' for h in header) + "\n" + "".join(",".join(map(repr, r)) + "\n" for r in rows))
    return path


def test_a_repeated_input_time_is_a_jump_and_discrete_inputs_are_held(build, tmp_path):
    """A continuous input is interpolated, jumps where a time is written twice (0.375 s, between two
    communication points: both step to it); a discrete one holds each row's value. Refused before:
    `time 0.375 does not increase`."""
    fmu = build("feedthrough")
    rows = [(-0.125, 0.0, 1.0), (0.375, 2.0, 1.0), (0.375, -2.0, 5.0), (0.875, 0.0, 5.0), (1.375, 4.0, 7.0)]
    given = write_input(tmp_path / "in.csv", ["time", "real_in", "real_discrete_in"], rows)
    ours, _ = master(fmu, tmp_path, 1.0, 0.25, input=given)
    theirs = reference(fmu, 1.0, 0.25, input=given)
    assert list(ours["time"]) == [0.0, 0.25, 0.375, 0.5, 0.75, 1.0]
    assert list(ours["real_out"]) == [0.5, 0.5, 1.5, -2.0, -1.5, -0.5], "held over each step, set at its start"
    assert list(ours["real_discrete_out"]) == [1.0, 1.0, 1.0, 5.0, 5.0, 5.0]
    assert_same(ours, theirs)


def test_an_fmu_that_ends_the_simulation_ends_the_run_normally(build, tmp_path):
    """The step past `end` returns fmi2Discard and fmi2GetBooleanStatus(fmi2Terminated) is true: the
    master ends there, exit 0, with a note, like fmpy (which records the last point twice; the master
    once). It exited 1 before: `fmi2DoStep returned fmi2Discard`."""
    fmu = build("stair")
    ours, said = master(fmu, tmp_path, 2.0, 0.25, params=["end=1.25"])
    theirs = reference(fmu, 2.0, 0.25, start_values={"end": 1.25})
    assert "note: Stair ended the simulation at t = 1.25 s" in said and "the results end at t = 1.25 s" in said, said
    assert list(ours["time"]) == [0.0, 0.25, 0.5, 0.75, 1.0, 1.25]
    assert list(ours["counter"]) == [1, 2, 3, 4, 5, 6]
    assert theirs[-1] == theirs[-2], "fmpy samples the end twice"
    assert_same(ours, theirs[:-1])


ALGEBRAIC_LOOP = """
stop = 1.0
step = 0.125
[[fmu]]
name = "a"
path = "{fmu}"
parameters = {{ k = 0.5 }}
[[fmu]]
name = "b"
path = "{fmu}"
parameters = {{ k = -0.75 }}
[[connection]]
from = "a.y"
to = "b.u"
[[connection]]
from = "b.y"
to = "a.u"
[[source]]
to = "a.w"
constant = 1.0
[[source]]
to = "b.w"
constant = 0.25
"""


def test_an_algebraic_loop_is_named_and_run_as_fmpy_runs_it(build, tmp_path):
    """Two FMUs whose outputs each depend directly on the other's (pythonfmu declares no
    dependencies: an output depends on every input) are an algebraic loop. The master names it and
    runs Jacobi, each input held at the producer's output of the step's start, as the same algorithm
    stepped by fmpy (examples/fmpy_coupled.py) does, bitwise."""
    system = tmp_path / "loop.toml"
    system.write_text(ALGEBRAIC_LOOP.format(fmu=build("gain")))
    ours, said = master(system, tmp_path)
    assert "note: an algebraic loop (a.y → b.u, b.y → a.u" in said and '"jacobi" lags it by a step' in said, said
    names, rows = fmpy_coupled.run(system, tmp_path / "fmpy")
    assert list(ours.dtype.names) == names and len(ours) == len(rows) == 9
    for k, name in enumerate(names):
        assert np.array_equal(ours[name].view(np.uint64), rows[:, k].view(np.uint64)), name
