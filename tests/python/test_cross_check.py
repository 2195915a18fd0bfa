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
    run = subprocess.run([CARGO, "run", "-q", "--release", "--", "cosim", *args], cwd=ROOT, capture_output=True,
                         text=True)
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


def assert_same_as_fmpy_coupled(ours, system, tmp_path):
    """The system's result is bitwise the one of its Jacobi algorithm stepped with fmpy."""
    names, rows = fmpy_coupled.run(system, tmp_path / "fmpy")
    assert list(ours.dtype.names) == names and len(ours) == len(rows)
    for k, name in enumerate(names):
        assert np.array_equal(ours[name].astype(np.float64).view(np.uint64), rows[:, k].view(np.uint64)), name


def write_input(path, header, rows):
    path.write_text(",".join(f'"{h}"' for h in header) + "\n" + "".join(",".join(map(repr, r)) + "\n" for r in rows))
    return path


def test_inputs_of_every_type_jump_or_hold_as_the_cross_check_rules_say(build, tmp_path):
    """A continuous Real input is interpolated and jumps where a time is written twice (0.375 s,
    between two communication points: both step to it); a discrete Real, an Integer and a Boolean
    (0/1) hold each row's value, and change where it changes (at 0.375 s and 0.625 s); a String input
    takes its value as a parameter. Refused before: `time 0.375 does not increase`, then `only Real
    variables can be connected or driven`."""
    fmu = build("feedthrough")
    header = ["time", "real_in", "real_discrete_in", "int_in", "bool_in"]
    rows = [(-0.125, 0.0, 1.0, 3, 0), (0.375, 2.0, 1.0, 3, 0), (0.375, -2.0, 5.0, -7, 1), (0.625, -1.0, 5.0, 9, 1),
            (0.875, 0.0, 5.0, 9, 0), (1.375, 4.0, 7.0, 9, 0)]
    given = write_input(tmp_path / "in.csv", header, rows)
    ours, _ = master(fmu, tmp_path, 1.0, 0.25, input=given, params=["string_in=hello"])
    theirs = reference(fmu, 1.0, 0.25, input=given, start_values={"string_in": "hello"})
    assert list(ours["time"]) == [0.0, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0]
    # Each output is the input set at the step's start: the values at the point before.
    assert list(ours["real_out"]) == [0.5, 0.5, 1.5, -2.0, -1.5, -1.0, -0.5, 0.0]
    assert list(ours["real_discrete_out"]) == [1.0, 1.0, 1.0, 5.0, 5.0, 5.0, 5.0, 5.0]
    assert list(ours["int_out"]) == [3, 3, 3, -7, -7, 9, 9, 9]
    assert list(ours["bool_out"]) == [0, 0, 0, 1, 1, 1, 1, 0]
    assert set(ours["string_length"]) == {5}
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
    assert len(ours) == 9
    assert_same_as_fmpy_coupled(ours, system, tmp_path)


TYPED_SYSTEM = """
stop = 1.0
step = 0.25
[[fmu]]
name = "stair"
path = "{stair}"
parameters = {{ end = 2.0 }}
[[fmu]]
name = "a"
path = "{feedthrough}"
parameters = {{ string_in = "hello" }}
[[fmu]]
name = "b"
path = "{feedthrough}"
[[connection]]
from = "stair.counter"
to = "a.int_in"
{connections}
[[source]]
to = "a.real_in"
constant = 1.5
[[source]]
to = "a.bool_in"
constant = 1
"""

CONNECTIONS = "".join(f'[[connection]]\nfrom = "a.{t}_out"\nto = "b.{t}_in"\n' for t in ("real", "int", "bool", "string"))


def test_connections_of_every_type_pass_values_as_fmpy_passes_them(build, tmp_path):
    """Integer, Boolean and String connections (and Real ones) in a Jacobi system: each input is the
    producer's output at the step's start, bitwise what the same algorithm stepped with fmpy gives
    (examples/fmpy_coupled.py). Refused before: only Real variables could be connected."""
    system = tmp_path / "typed.toml"
    system.write_text(TYPED_SYSTEM.format(stair=build("stair"), feedthrough=build("feedthrough"), connections=CONNECTIONS))
    ours, _ = master(system, tmp_path)
    assert list(ours["b.int_out"]) == [0, 0, 1, 2, 3], "the counter, two steps late"
    assert list(ours["b.bool_out"]) == [0, 1, 1, 1, 1] and list(ours["b.string_length"]) == [0, 5, 5, 5, 5]
    assert_same_as_fmpy_coupled(ours, system, tmp_path)


def failing_master(target, tmp_path, *args):
    run = subprocess.run([CARGO, "run", "-q", "--release", "--", "cosim", str(target), "--out",
                          str(tmp_path / "o.csv"), "--quiet", *args], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 1, run.stderr
    return run.stderr


def test_a_connection_or_an_input_of_another_type_is_refused_naming_both(build, tmp_path):
    system = tmp_path / "typed.toml"
    wrong = CONNECTIONS.replace('"b.int_in"', '"b.real_discrete_in"')
    system.write_text(TYPED_SYSTEM.format(stair=build("stair"), feedthrough=build("feedthrough"), connections=wrong))
    said = failing_master(system, tmp_path)
    assert "connection[2]: `a.int_out` is an Integer but `b.real_discrete_in` is a Real" in said, said
    given = write_input(tmp_path / "in.csv", ["time", "int_in"], [(0.0, 1.0), (0.5, 2.5)])
    said = failing_master(build("feedthrough"), tmp_path, "--stop", "1", "--step", "0.25", "--input", str(given))
    assert "at t = 0.5 s: 2.5 for `int_in`, an Integer: it takes a whole number" in said, said


def test_a_stiff_fmu_stepped_finely_follows_its_input_as_under_fmpy(build, tmp_path):
    """Steps of 2⁻¹² s (a quarter of the stability limit 2/lam = 1 ms; 1,024 of them) under an input
    that jumps from 0 to 1 at 1/16 s: the lag follows it without overshoot, bitwise as under fmpy;
    with steps of 2⁻⁷ s it blows up, the same way in both."""
    fmu = build("stiff")
    given = write_input(tmp_path / "in.csv", ["time", "u"], [(0.0, 0.0), (0.0625, 0.0), (0.0625, 1.0), (1.0, 1.0)])
    ours, _ = master(fmu, tmp_path, 0.25, 2.0 ** -12, input=given)
    theirs = reference(fmu, 0.25, 2.0 ** -12, input=given)
    assert len(ours) == 1025 and ours["x"][-1] > 1.0 - 1e-12 and np.all(np.diff(ours["x"]) >= 0)
    assert_same(ours, theirs)
    ours, _ = master(fmu, tmp_path, 0.25, 2.0 ** -7, input=given)
    theirs = reference(fmu, 0.25, 2.0 ** -7, input=given)
    assert np.abs(ours["x"]).max() > 1e10
    assert_same(ours, theirs)
