"""The tank FMU on a support modelled in OpenSeesPy (examples/opensees/), against known answers.

- Rollback: the OpenSees model saved, stepped, restored (twice) and stepped on gives bitwise the
  run that never went back, with its base hinge yielding; its base shear is the equilibrium of its
  masses' inertia with the liquid's force.
- The pythonfmu OpenSees FMU coupled with the tank FMU (examples/opensees/elevated_tank.toml, 3 s):
  `slosh cosim` and examples/fmpy_coupled.py give bitwise the same results with jacobi,
  gauss-seidel and iterative.
- Linear tank on an elastic SDOF-equivalent OpenSees support (a guided beam, massless, 5 t on top),
  iterative coupling: the coupled natural periods (Prony fit of the free vibration after a pulse)
  against the same linear system (support + impulsive mass + three convective oscillators,
  EN 1998-4 A.4 masses) and the codes' two-mass model (EN 1998-4; Housner 1963); the time history
  against that system integrated exactly; and the whole coupled run against the same one with
  slosh_support.fmu instead of OpenSees.
- A heavy liquid (impulsive 3.64 t on 2 t): `slosh cosim` stops jacobi and gauss-seidel with its
  divergence error; iterative (through fmpy_coupled) runs stably and agrees with the exact solution.

openseespy needs libblas.so.3 (.ci/run unpacks one into .venv/blas). Without openseespy these
tests skip, saying why; with SLOSH_REQUIRE_OPENSEES=1 (set by .ci/run) they fail instead.
"""

import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "opensees"
CARGO = os.environ.get("CARGO", "cargo")
sys.path.insert(0, str(ROOT / "examples"))
sys.path.insert(0, str(EXAMPLES))
import fmpy_coupled  # noqa: E402
import two_mass  # noqa: E402


def opensees_or_skip():
    import support_model

    try:
        return support_model.import_opensees()
    except Exception as e:  # ImportError, or RuntimeError with the BLAS advice
        if os.environ.get("SLOSH_REQUIRE_OPENSEES") == "1":
            pytest.fail(f"SLOSH_REQUIRE_OPENSEES=1 but openseespy does not load: {e}")
        pytest.skip(f"openseespy does not load: {e}")


@pytest.fixture(scope="session")
def opensees_fmu(tmp_path_factory):
    opensees_or_skip()
    import build_fmu

    return build_fmu.build(tmp_path_factory.mktemp("opensees"))


@pytest.fixture(scope="session")
def slosh_support_fmu(fmu_path, tmp_path_factory):
    beside = Path(fmu_path).with_name("slosh_support.fmu")
    if beside.is_file():
        return beside
    out = tmp_path_factory.mktemp("support")
    result = subprocess.run([CARGO, "run", "-q", "--release", "--", "fmu", "--out", str(out)], cwd=ROOT,
                            capture_output=True, text=True, check=True)
    return next(Path(p) for p in result.stdout.split() if p.endswith("slosh_support.fmu"))


def cosim(system, expect_failure=False):
    run = subprocess.run([CARGO, "run", "-q", "--release", "--", "cosim", str(system), "--quiet"], cwd=ROOT,
                         capture_output=True, text=True)
    if expect_failure:
        assert run.returncode != 0, f"slosh cosim {system} succeeded"
        return run.stderr
    assert run.returncode == 0, f"slosh cosim {system} failed:\n{run.stdout}\n{run.stderr}"
    return run.stderr


def toml_value(v):
    if isinstance(v, dict):
        return "{ " + ", ".join(f'"{k}" = {toml_value(x)}' for k, x in v.items()) + " }"
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, str):
        return f'"{v}"'
    return repr(v)


def write_system(spec, path):
    """The spec as a TOML system file (the subset of TOML system files use)."""
    lines = [f"{k} = {toml_value(v)}" for k, v in spec.items() if not isinstance(v, (dict, list))]
    for k, v in spec.items():
        if isinstance(v, dict):
            lines += [f"[{k}]"] + [f"{kk} = {toml_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list):
            for item in v:
                lines += [f"[[{k}]]"] + [f"{kk} = {toml_value(vv)}" for kk, vv in item.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def read_csv(path):
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


# An elastic SDOF-equivalent support: a massless guided beam of 10 m with 5 t on top, T = 0.4 s dry.
MASS, HEIGHT = 5000.0, 10.0
STIFFNESS = MASS * (2 * math.pi / 0.4) ** 2
TANK = {"method": "linear", "linear.modes": 3, "linear.damping_ratio": 0.005}
LIQUID = 3.0 * 2.0 * 1.0 * 1000.0


def sdof_system(opensees, tank, source, stop, mass=MASS, algorithm="iterative", out=None):
    spec = {
        "start": 0.0, "stop": stop, "step": 0.01, "algorithm": algorithm,
        "iteration": {"absolute_tolerance": 1e-3},
        "fmu": [
            {"name": "structure", "path": str(opensees),
             "parameters": {"kind": 2, "height": HEIGHT, "elements": 1, "EI": STIFFNESS * HEIGHT**3 / 12,
                            "top_mass": mass, "damping_ratio": 0.02, "substeps": 1}},
            {"name": "tank", "path": str(tank), "parameters": TANK},
        ],
        "connection": [{"from": "structure.a_top", "to": "tank.a_x"},
                       {"from": "tank.force_net_x", "to": "structure.F_fluid"}],
        "source": [{"to": "structure.a_g", **source}],
        "output": {"variables": ["structure.u_top", "structure.a_top", "tank.force_net_x", "structure.base_shear"]},
    }
    if out is not None:
        spec["output"]["file"] = str(out)
    return spec


def exact(mass, times, a_g):
    """The same linear system (EN 1998-4 masses of the tank's three kept modes) integrated exactly."""
    modes, m = two_mass.convective(3.0, 2.0, modes=3)
    system = two_mass.Coupled(mass, STIFFNESS, 0.02, m - sum(mj for mj, _ in modes), modes, 0.005)
    return system, system.history(times, a_g)


def pulse_record(path, stop, h=0.01):
    """A half-sine ground pulse of 2 m/s² over 0.1 s, then rest, as a record CSV (in g)."""
    t = np.arange(0.0, stop + h / 2, h)
    a = np.where(t < 0.1, 2.0 * np.sin(np.pi * t / 0.1), 0.0)
    path.write_text("time_s,accel_g\n" + "".join(f"{float(x)!r},{float(y) / 9.80665!r}\n" for x, y in zip(t, a)))
    return t, a


def test_rollback_is_bitwise_and_base_shear_is_in_equilibrium():
    opensees_or_skip()
    from support_model import Support, SupportParameters

    p = SupportParameters(hinge_yield_moment=1.5e5, shaft_mass=200.0)

    def run(rollbacks):
        s, rows = Support(p), []
        for k in range(300):
            a, force, moment = 3.0 * math.sin(2 * math.pi * 1.7 * k * 0.01), 4e3 * math.cos(0.02 * k), 1e3 * math.sin(0.03 * k)
            state = s.save()
            for r in range(rollbacks):
                s.step(0.01, a + 1.0 + r, 2 * force, moment)
                s.restore(state)
            s.step(0.01, a, force, moment)
            o = s.outputs()
            inertia = sum(m * (a + s.ops.nodeAccel(n, 1)) for n, m in s.masses.items())
            rows.append([o[k] for k in sorted(o)] + [force - inertia])
        s.close()
        return np.array(rows), sorted(o)

    straight, names = run(0)
    assert np.abs(straight[:, names.index("hinge_rotation")]).max() > 1.5e5 / p.hinge_k(), "the hinge yields"
    np.testing.assert_array_equal(run(2)[0], straight)
    shear = straight[:, names.index("base_shear")]
    np.testing.assert_allclose(shear, straight[:, -1], rtol=0, atol=1e-6 * np.abs(shear).max())


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel", "iterative"])
def test_master_and_fmpy_give_the_same_elevated_tank(tmp_path, fmu_path, opensees_fmu, algorithm):
    spec = tomllib.loads((EXAMPLES / "elevated_tank.toml").read_text())
    spec.update(stop=3.0, algorithm=algorithm)
    spec["fmu"][0]["path"], spec["fmu"][1]["path"] = str(opensees_fmu), str(fmu_path)
    spec["source"][0]["record"]["path"] = str(ROOT / "records" / "KOBE_SHI000.csv")
    spec["output"] = {"variables": spec["output"]["variables"], "file": str(tmp_path / "rust.csv")}
    system = write_system(spec, tmp_path / "system.toml")
    cosim(system)
    rust = read_csv(tmp_path / "rust.csv")
    _, python = fmpy_coupled.run(system, tmp_path / "fmus")
    assert rust.shape == python.shape == (301, 10)
    assert np.abs(rust[:, 1]).max() > 1e-6, "the record moves the structure (its first 3 s are weak: 10 µm)"
    np.testing.assert_array_equal(rust, python)


def test_coupled_periods_and_history_are_the_linear_systems(tmp_path, fmu_path, opensees_fmu):
    t, a = pulse_record(tmp_path / "pulse.csv", 10.0)
    spec = sdof_system(opensees_fmu, fmu_path, {"record": {"path": str(tmp_path / "pulse.csv")}}, 10.0)
    _, rows = fmpy_coupled.run(tmp_path / "system.toml", tmp_path / "fmus", spec=spec)
    system, reference = exact(MASS, t, np.concatenate([[0.0], a[:-1]]))
    # Periods: the convective-dominated and the structural mode.
    model = system.periods()
    measured = two_mass.prony_periods(rows[:, 1], 0.01, 4, skip=20)
    for expected in (model[0], model[-1]):
        nearest = min(measured, key=lambda x: abs(x - expected))
        assert abs(nearest / expected - 1) < 2e-3, (expected, measured)  # measured: 0.07 %, 0.13 %
    modes, m = two_mass.convective(3.0, 2.0, modes=1)
    en = two_mass.Coupled(MASS, STIFFNESS, 0.02, m - modes[0][0], modes).periods()
    mi, m1, w1 = two_mass.housner(3.0, 2.0)
    housner = two_mass.Coupled(MASS, STIFFNESS, 0.02, mi, [(m1, w1)]).periods()
    for code, tolerance in ((en, 0.01), (housner, 0.03)):  # measured: EN 0.07 / 0.65 %, Housner 0.2 / 2.0 %
        for expected in code:
            nearest = min(measured, key=lambda x: abs(x - expected))
            assert abs(nearest / expected - 1) < tolerance, (code, measured)
    # The history (the OpenSees FMU holds its inputs: Newmark sees the ground a step late, so the
    # reference is driven by the record delayed by a step): Newmark's and the coupling's error,
    # 3.0 % of the peak at h = 0.01 s (1.2 % at h = 0.005 s).
    for c in range(4):
        peak = np.abs(reference[:, c]).max()
        assert np.abs(rows[:, 1 + c] - reference[:, c]).max() < 0.04 * peak, c


def test_sdof_equivalent_opensees_support_is_the_slosh_support(tmp_path, fmu_path, opensees_fmu, slosh_support_fmu):
    source = {"harmonic": {"amplitude": 1.0, "frequency": 1.2}}
    spec = sdof_system(opensees_fmu, fmu_path, source, 4.0)
    _, ours = fmpy_coupled.run(tmp_path / "system.toml", tmp_path / "a", spec=spec)
    spec["fmu"][0] = {"name": "structure", "path": str(slosh_support_fmu),
                      "parameters": {"mass": MASS, "stiffness": STIFFNESS, "damping_ratio": 0.02}}
    spec["connection"][0]["from"] = "structure.a_tank"
    spec["output"]["variables"] = ["structure.u", "structure.a_tank", "tank.force_net_x", "structure.base_shear"]
    _, theirs = fmpy_coupled.run(tmp_path / "system.toml", tmp_path / "b", spec=spec)
    # OpenSees sees the ground a step late (held inputs), slosh_support ramps it: row k + 1 against k.
    for c in range(1, 5):
        peak = np.abs(theirs[:, c]).max()
        assert peak > 0
        # Newmark against exact: measured 1.7 % of the peak displacement at h = 0.01 s.
        assert np.abs(ours[1:, c] - theirs[:-1, c]).max() < 0.025 * peak, c


def test_heavy_liquid_explicit_coupling_is_detected_unstable_and_iterative_is_stable(tmp_path, fmu_path, opensees_fmu):
    mass = 2000.0  # the liquid's impulsive mass is 3.64 t
    t = np.arange(0.0, 6.0 + 0.005, 0.01)
    source = {"harmonic": {"amplitude": 1.0, "frequency": 1.2}}
    for algorithm in ("jacobi", "gauss-seidel"):
        spec = sdof_system(opensees_fmu, fmu_path, source, 6.0, mass, algorithm, tmp_path / f"{algorithm}.csv")
        error = cosim(write_system(spec, tmp_path / f"{algorithm}.toml"), expect_failure=True)
        assert "the explicit coupling diverges on the connection" in error, error
        assert "tank.force_net_x → structure.F_fluid" in error or "structure.a_top → tank.a_x" in error, error
        assert 'Use algorithm = "iterative"' in error
    # Iterative through fmpy_coupled (the master's algorithm, bitwise: see the elevated tank's test):
    # slosh cosim runs it too, but aborts at its exit with this model (docs/opensees.md).
    spec = sdof_system(opensees_fmu, fmu_path, source, 6.0, mass, "iterative")
    _, rows = fmpy_coupled.run(tmp_path / "iterative.toml", tmp_path / "fmus", spec=spec)
    _, reference = exact(mass, t, np.concatenate([[0.0], np.sin(2 * np.pi * 1.2 * t[:-1])]))
    for c in range(4):
        peak = np.abs(reference[:, c]).max()
        assert np.abs(rows[:, 1 + c] - reference[:, c]).max() < 0.05 * peak, c


def test_elevated_tank_example_prints_its_summary(tmp_path, fmu_path, opensees_fmu):
    import elevated_tank

    spec = tomllib.loads((EXAMPLES / "elevated_tank.toml").read_text())
    spec["fmu"][0]["path"], spec["fmu"][1]["path"] = str(opensees_fmu), str(fmu_path)
    spec["source"][0]["record"]["path"] = str(ROOT / "records" / "KOBE_SHI000.csv")
    spec["stop"] = 2.0
    spec.pop("output")
    system = write_system(spec, tmp_path / "system.toml")
    result = elevated_tank.run(system, work=tmp_path / "fmus")
    figures = elevated_tank.summary(result)
    assert figures["liquid_mass_kg"] == LIQUID
    assert all(math.isfinite(v) and v >= 0 for v in figures.values())
    assert figures["peak_base_shear_rigid_liquid_N"] > 0 and figures["peak_wave_height_m"] > 0
    elevated_tank.print_summary(figures)
