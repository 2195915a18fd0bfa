"""The Rust co-simulation master against fmpy.

- The coupled system of examples/coupled_system.toml (record → support FMU ↔ tank FMU, Jacobi): the
  master (`slosh cosim`) and examples/fmpy_coupled.py, which repeats the algorithm call for
  call with fmpy, give bitwise the same results.
- A foreign FMU: a spring-mass oscillator built here with pythonfmu, run by the master's one-FMU shortcut
  (inputs from a CSV, a parameter) and by fmpy's simulate_fmu, gives the same results. pythonfmu's binary
  expects the host process to provide libpython (the FMU declares needsExecutionTool="true"): the master
  loads it itself (slosh::cosim::python), and says what to do when it cannot.
- Failure paths with a pythonfmu FMU that fails on purpose (fmi2Fatal, a failing fmi2Terminate): the
  run stops with a non-zero exit code and the FMU's own message, the results up to the failure are
  kept, and no function is called on an instance the standard declares unusable; a discarded step
  the FMU ends the simulation on (pythonfmu's fmi2Terminated) ends the run normally.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
CARGO = os.environ.get("CARGO", "cargo")
sys.path.insert(0, str(ROOT / "examples"))
import fmpy_coupled  # noqa: E402


def cargo(*args, env=None):
    result = subprocess.run([CARGO, *args], cwd=ROOT, capture_output=True, text=True, env=env)
    assert result.returncode == 0, f"cargo {' '.join(args)} failed:\n{result.stdout}\n{result.stderr}"
    return result.stdout


def master(*args, env=None):
    return cargo("run", "-q", "--release", "--", "cosim", *args, "--quiet", env=env)


def failing_master(*args, env=None):
    """Runs `slosh cosim` expecting it to fail; returns its stderr."""
    result = subprocess.run([CARGO, "run", "-q", "--release", "--", "cosim", *args, "--quiet"], cwd=ROOT,
                            capture_output=True, text=True, env=env)
    assert result.returncode != 0, f"slosh cosim {' '.join(args)} succeeded:\n{result.stdout}\n{result.stderr}"
    return result.stderr


def read_results(path):
    with open(path) as f:
        names = [h.split(" [")[0].strip('"') for h in f.readline().strip().split(",")]
    return names, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def coupled_system(tmp_path, tank, support, stop):
    text = (ROOT / "examples" / "coupled_system.toml").read_text()
    text = text.replace('"../fmu/slosh_support.fmu"', f'"{support}"').replace('"../fmu/slosh_tank.fmu"', f'"{tank}"')
    text = text.replace('"../records/', f'"{ROOT}/records/').replace("stop = 20.0", f"stop = {stop}")
    text = text.replace('"../out/coupled_system.csv"', '"rust.csv"').replace('plot = "../out/coupled_system.svg"', "")
    path = tmp_path / "system.toml"
    path.write_text(text)
    return path


def test_master_and_fmpy_give_the_same_coupled_results(tmp_path, fmu_path, support_fmu):
    system = coupled_system(tmp_path, fmu_path, support_fmu, 8.0)
    master(str(system))
    names, rust = read_results(tmp_path / "rust.csv")
    fmpy_names, python = fmpy_coupled.run(system, tmp_path / "fmus")
    assert names == fmpy_names
    assert rust.shape == python.shape == (801, 7)
    assert np.abs(rust[:, 1:]).max() > 0.0, "the record moves the system"
    np.testing.assert_array_equal(rust, python)


OSCILLATOR = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Real


class Oscillator(Fmi2Slave):
    """Spring-mass oscillator m x'' + k x = F, semi-implicit Euler, 10 sub-steps per step."""

    description = "Spring-mass oscillator"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.m, self.k, self.x, self.v, self.F = 2.0, 50.0, 0.1, 0.0, 0.0
        self.register_variable(Real("m", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("k", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("F", causality=Fmi2Causality.input))
        self.register_variable(Real("x", causality=Fmi2Causality.output))
        self.register_variable(Real("v", causality=Fmi2Causality.output))

    def do_step(self, current_time, step_size):
        dt = step_size / 10
        for _ in range(10):
            self.v += dt * (self.F - self.k * self.x) / self.m
            self.x += dt * self.v
        return True
'''


def test_master_runs_a_pythonfmu_fmu_like_fmpy(tmp_path):
    from fmpy import simulate_fmu
    from pythonfmu.builder import FmuBuilder

    script = tmp_path / "oscillator.py"
    script.write_text(OSCILLATOR)
    fmu = FmuBuilder.build_FMU(script, dest=tmp_path)
    t = np.array([0.0, 1.0, 2.0, 3.0])
    force = np.array([0.0, 4.0, -2.0, 1.0])
    (tmp_path / "in.csv").write_text("time,F\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, force)))
    master(str(fmu), "--stop", "3", "--step", "0.01", "--input", str(tmp_path / "in.csv"), "--param", "k=80",
           "--out", str(tmp_path / "rust.csv"))
    names, rust = read_results(tmp_path / "rust.csv")
    assert names == ["time", "x", "v"]
    inputs = np.array(list(zip(t, force)), dtype=[("time", np.float64), ("F", np.float64)])
    ref = simulate_fmu(str(fmu), stop_time=3.0, step_size=0.01, output_interval=0.01, input=inputs,
                       start_values={"k": 80.0}, output=["x", "v"])
    assert len(ref) == len(rust) == 301
    np.testing.assert_allclose(rust[:, 0], ref["time"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rust[:, 1], ref["x"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(rust[:, 2], ref["v"], rtol=0, atol=1e-12)
    assert np.abs(rust[:, 1]).max() > 0.05


FAULTY = '''
from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status


class Faulty(Fmi2Slave):
    """y = t, n = 10 t. mode 1: fmi2DoStep returns fmi2Discard from t = 0.5 on; 2: it raises
    (fmi2Fatal); 3: fmi2Terminate raises; 4: y is NaN after initialisation; 5: reading n raises
    from t = 0.5 on."""

    description = "An FMU that fails on purpose"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.mode, self.y = 0, 0.0
        self.register_variable(Integer("mode", causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed))
        self.register_variable(Real("y", causality=Fmi2Causality.output,
                                    getter=lambda: float("nan") if self.mode == 4 else self.y))
        self.register_variable(Integer("n", causality=Fmi2Causality.output, getter=self.count))

    def count(self):
        if self.mode == 5 and self.y >= 0.5 - 1e-9:
            raise RuntimeError("no count")
        return round(10 * self.y)

    def exit_initialization_mode(self):
        self.log("initialised", Fmi2Status.ok)
        self.log("a warning from the initialisation", Fmi2Status.warning)

    def do_step(self, current_time, step_size):
        if current_time >= 0.5 - 1e-9 and self.mode == 1:
            self.log(f"cannot step from {current_time}", Fmi2Status.discard)
            return False
        if current_time >= 0.5 - 1e-9 and self.mode == 2:
            raise RuntimeError(f"boom at {current_time}")
        self.y = current_time + step_size
        return True

    def terminate(self):
        self.log("terminate was called", Fmi2Status.warning)
        if self.mode == 3:
            raise RuntimeError("cannot write the final report")
'''


@pytest.fixture(scope="session")
def faulty_fmu(tmp_path_factory):
    from pythonfmu.builder import FmuBuilder

    folder = tmp_path_factory.mktemp("faulty")
    script = folder / "faulty.py"
    script.write_text(FAULTY)
    return FmuBuilder.build_FMU(script, dest=folder)


def run_faulty(tmp_path, fmu, mode, complete=False):
    """The master's error and the rows it kept: in out.csv if the run was complete, else in
    out.partial.csv, whose last line says it is partial (and no out.csv)."""
    out = tmp_path / "out.csv"
    stderr = failing_master(str(fmu), "--stop", "1", "--step", "0.1", "--param", f"mode={mode}", "--out", str(out))
    if complete:
        return stderr, read_results(out)[1]
    partial = tmp_path / "out.partial.csv"
    assert not out.exists() and f"are in {partial}" in stderr, stderr
    assert partial.read_text().splitlines()[-1].startswith("# partial: rows to t = "), partial.read_text()
    return stderr, read_results(partial)[1]


def test_a_discarded_step_the_fmu_ends_on_ends_the_run_normally_and_terminates_it(tmp_path, faulty_fmu):
    """pythonfmu answers fmi2GetBooleanStatus(fmi2Terminated) with true after a step that returned
    fmi2Discard: the FMU ended the simulation, and the run ends there normally (exit 0, as fmpy does),
    with a note that gives the FMU's message; the results up to it are complete."""
    out = tmp_path / "out.csv"
    run = subprocess.run([CARGO, "run", "-q", "--release", "--", "cosim", str(faulty_fmu), "--stop", "1", "--step", "0.1",
                          "--param", "mode=1", "--out", str(out), "--quiet"], cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert "note: Faulty ended the simulation at t = 0.5 s" in run.stderr and "cannot step from 0.5" in run.stderr
    assert "a warning from the initialisation" in run.stderr, "a warning is shown without debug logging"
    assert "initialised" not in run.stderr, "information is shown only with debug logging"
    assert "terminate was called" in run.stderr, "the FMU is terminated"
    np.testing.assert_allclose(read_results(out)[1][:, 0], np.arange(6) / 10, atol=1e-12)


def test_a_fatal_fmu_is_not_called_again_and_its_results_are_kept(tmp_path, faulty_fmu):
    stderr, rows = run_faulty(tmp_path, faulty_fmu, 2)
    assert "fmi2DoStep returned fmi2Fatal" in stderr and "boom at 0.5" in stderr, stderr
    assert "terminate was called" not in stderr, "no function may be called after fmi2Fatal"
    np.testing.assert_allclose(rows[:, 0], np.arange(6) / 10, atol=1e-12)


def test_a_failing_terminate_fails_the_run_and_keeps_every_result(tmp_path, faulty_fmu):
    stderr, rows = run_faulty(tmp_path, faulty_fmu, 3, complete=True)
    # pythonfmu reports the exception of its terminate as "unknown error"; the warning before it shows.
    assert "terminating the FMUs: Faulty: fmi2Terminate returned fmi2Fatal" in stderr, stderr
    assert "terminate was called" in stderr, stderr
    np.testing.assert_allclose(rows[:, 0], np.arange(11) / 10, atol=1e-12)


def test_unusable_outputs_after_initialisation_claim_no_results(tmp_path, faulty_fmu):
    out = tmp_path / "out.csv"
    stderr = failing_master(str(faulty_fmu), "--stop", "1", "--step", "0.1", "--param", "mode=4", "--out", str(out))
    assert "after the initialisation: Faulty.y is not finite (NaN)" in stderr, stderr
    assert "results" not in stderr and not out.exists(), "no results file is claimed or left"


def test_a_failing_read_of_a_recorded_output_keeps_the_rows_before_it(tmp_path, faulty_fmu):
    stderr, rows = run_faulty(tmp_path, faulty_fmu, 5)
    assert "stopped at t = 0.4 s" in stderr and "fmi2GetInteger returned fmi2Fatal" in stderr, stderr
    np.testing.assert_allclose(rows[:, 0], np.arange(5) / 10, atol=1e-12)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.partial.csv"], "no temporary file is left"


def test_without_a_shared_libpython_the_master_says_what_to_do(tmp_path, faulty_fmu):
    """The interpreter SLOSH_PYTHON names has no shared libpython (here it is no interpreter at all):
    the error names the missing symbol, why the FMU needs it and how to provide it."""
    env = dict(os.environ, SLOSH_PYTHON=str(tmp_path / "no-python"))
    stderr = failing_master(str(faulty_fmu), "--stop", "1", "--step", "0.1", "--out", str(tmp_path / "o.csv"), env=env)
    assert "undefined symbol: _Py" in stderr and "needsExecutionTool = true" in stderr, stderr
    assert "set SLOSH_PYTHON to a Python 3 interpreter with a shared libpython" in stderr, stderr
