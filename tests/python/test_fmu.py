"""The tank FMU through fmpy: validation, results against the library, FMU state, misuse, instances,
and the linear method against closed-form answers."""

import ctypes
import math
import zipfile

from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Discard,
    fmi2Error,
    fmi2OK,
    fmi2Warning,
)
from fmpy.fmi1 import FMICallException
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu, validate_model_description

G = 9.81
ROOT = Path(__file__).resolve().parents[2]
# Items of the FMU's enumerations (test_enumeration_items_are_the_declared_ones checks them).
LINEAR, SEED = 1, 3  # Method
ADAPTIVE = 3  # TimeStepPolicy

# A linear-method scene, as scene-file fields and as FMU start values.
SCENE = {"fill_height": 1.5, "method": "linear", "probes": [0.75, 2.0]}
START = {"fill_height": 1.5, "method": LINEAR, "probe_count": 2, "probes[0]": 0.75, "probes[1]": 2.0}


def record(n=301, dt=0.01):
    """A short synthetic ground motion: a decaying 0.7 Hz burst [m/s²] at t = k·dt."""
    t = np.arange(n) * dt
    a = 1.5 * np.sin(2 * math.pi * 0.7 * t) * np.exp(-0.5 * t)
    return t, a


def outputs_of(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


def bits(array):
    return np.ascontiguousarray(array).view(np.uint64)


@pytest.fixture(scope="module")
def md(fmu_path):
    return read_model_description(fmu_path, validate=True)


@pytest.fixture(scope="module")
def unzipdir(fmu_path, tmp_path_factory):
    return extract(fmu_path, unzipdir=str(tmp_path_factory.mktemp("unzipped")))


class Slave:
    """An FMU2Slave with a logger that collects (status, category, message)."""

    def __init__(self, md, unzipdir, name="tank"):
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        libc = ctypes.CDLL(None)
        libc.calloc.restype = ctypes.c_void_p
        self.callbacks = fmi2CallbackFunctions()
        self._keep = [
            fmi2CallbackLoggerTYPE(log),
            fmi2CallbackAllocateMemoryTYPE(libc.calloc),
            fmi2CallbackFreeMemoryTYPE(libc.free),
        ]
        self.callbacks.logger, self.callbacks.allocateMemory, self.callbacks.freeMemory = self._keep
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(
            guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name
        )
        self.fmu.instantiate(callbacks=self.callbacks)

    def start(self, values=START):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in values.items():
            if isinstance(value, int):
                self.fmu.setInteger([self.vr[name]], [value])
            else:
                self.fmu.setReal([self.vr[name]], [value])
        self.fmu.exitInitializationMode()

    def outputs(self):
        return self.fmu.getReal([self.vr[n] for n in outputs_of(self.md)])

    def step(self, t, h, a):
        self.fmu.setReal([self.vr["a_x"]], [a])
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        return self.outputs()

    def last(self):
        return self.messages[-1][2] if self.messages else ""

    def close(self):
        self.fmu.freeInstance()


@pytest.fixture
def slave(md, unzipdir):
    s = Slave(md, unzipdir)
    yield s
    s.close()


def test_fmpy_validation_reports_nothing(fmu_path, md):
    assert validate_fmu(fmu_path) == []
    entries = set(zipfile.ZipFile(fmu_path).namelist())
    assert entries == {"modelDescription.xml", "binaries/linux64/slosh_tank.so", "documentation/index.html"}
    assert validate_model_description(md, validate_variable_names=True, validate_model_structure=True) == []
    cs = md.coSimulation
    assert cs.canHandleVariableCommunicationStepSize and cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canInterpolateInputs and not cs.canBeInstantiatedOnlyOncePerProcess
    assert {c.name for c in md.logCategories} == {"logStatusError", "logStatusDiscard", "logStatusWarning", "logAll"}
    units = {u.name for u in md.unitDefinitions}
    assert {"m", "m/s2", "N", "N.m", "Pa", "J"} <= units


def test_declared_ranges_are_those_the_fmu_enforces(md, slave):
    """The XML declares the scene validation's fixed ranges, so that a tool can check values up front (FMI
    bounds are inclusive: a strict one, tank.length > 0, is declared at its value); the FMU refuses a value
    outside them when it is set, naming the declared range."""
    declared = {v.name: (v.min, v.max) for v in md.modelVariables if v.causality == "parameter"}
    assert declared["sph.nx"] == ("4", "4000")
    assert declared["linear.modes"] == ("1", "500")
    assert declared["tank.length"] == ("0.0", None)
    assert declared["sph.dt"] == ("0.0", "0.01")
    assert declared["linear.damping_ratio"] == declared["auto.tolerance"] == ("0.0", "1.0")
    unbounded = {n for n, (low, high) in declared.items() if low is None and high is None}
    assert unbounded == {"method", "sph.time_step", "vtk.folder"}, "every other parameter has a fixed range"
    fmu, vr = slave.fmu, slave.vr
    expect_error(slave, lambda: fmu.setInteger([vr["sph.nx"]], [0]), "sph.nx = 0: 0 is outside [4, 4000]")
    fmu.reset()
    expect_error(slave, lambda: fmu.setReal([vr["tank.length"]], [-3.0]), "tank.length = -3.0: -3.0 is below the minimum 0.0")


def test_a_reference_of_another_type_names_the_variable(slave):
    """A value reference used with the wrong type says which variable it is and which function to use:
    an Enumeration goes through fmi2SetInteger, with its items."""
    fmu, vr = slave.fmu, slave.vr
    expect_error(
        slave,
        lambda: fmu.setString([vr["method"]], ["linear"]),
        "no String variable has value reference 8: it is method, an Enumeration "
        "(1 = linear, 2 = nonlinear, 3 = seed, 4 = delta, 5 = auto), set with fmi2SetInteger",
    )
    fmu.reset()
    expect_error(
        slave,
        lambda: fmu.setReal([vr["sph.nx"]], [30.0]),
        "no Real variable has value reference 9: it is sph.nx, an Integer, set with fmi2SetInteger",
    )


def kobe(duration):
    """The bundled KOBE_SHI000 record [m/s²] (time_s, accel_g columns; standard gravity), to `duration`."""
    data = np.genfromtxt(ROOT / "records" / "KOBE_SHI000.csv", delimiter=",", names=True, encoding="utf-8-sig")
    dt = data["time_s"][1] - data["time_s"][0]
    n = int(round(duration / dt)) + 1
    return np.arange(n) * dt, data["accel_g"][:n] * 9.80665


SPH = {"method": "seed", "fill_height": 1.5, "sph": {"nx": 20, "time_step": "adaptive", "cfl": 0.1}}
SPH_START = {"method": SEED, "fill_height": 1.5, "sph.nx": 20, "sph.time_step": ADAPTIVE, "sph.cfl": 0.1}


def test_enumeration_items_are_the_declared_ones(md):
    items = {(t.name, i.name): int(i.value) for t in md.typeDefinitions for i in t.items}
    assert items[("Method", "linear")] == LINEAR and items[("Method", "seed")] == SEED
    assert items[("TimeStepPolicy", "adaptive")] == ADAPTIVE


@pytest.mark.parametrize(
    "scene, start, signal",
    [(SCENE, START, lambda: kobe(15.0)), (SPH, SPH_START, lambda: record(16))],
    ids=["linear-kobe", "seed-synthetic"],
)
def test_simulate_fmu_with_a_record_is_the_library_result(fmu_path, md, library_run, scene, start, signal):
    """simulate_fmu sets a_x = a[k] at t[k] and the FMU holds it over the step; the library run with the
    same held input gives the same bits in every output at every point."""
    t, a = signal()
    signals = np.array(list(zip(t, a)), dtype=[("time", np.float64), ("a_x", np.float64)])
    names = outputs_of(md)
    result = simulate_fmu(
        fmu_path, start_time=0.0, stop_time=t[-1], output_interval=t[1], input=signals, start_values=start, output=names
    )
    reference = library_run(scene, t, a)
    assert len(result) == len(reference) == len(t)
    np.testing.assert_array_equal(result["time"], t)
    assert np.abs(result["eta_right"]).max() > 0, "the liquid moves"
    for n in names:
        assert np.array_equal(bits(result[n]), bits(reference[n])), n


def test_serialized_state_round_trip_is_bitwise(md, unzipdir):
    t, a = record(61)
    h = t[1]
    first = Slave(md, unzipdir)
    first.start()
    for k in range(30):
        first.step(t[k], h, a[k])
    state = first.fmu.getFMUstate()
    serialized = first.fmu.serializeFMUstate(state)
    uninterrupted = [first.step(t[k], h, a[k]) for k in range(30, 60)]

    second = Slave(md, unzipdir, name="second")
    second.start({"fill_height": 2.5, "method": LINEAR})
    restored = second.fmu.deSerializeFMUstate(serialized)
    second.fmu.setFMUstate(restored)
    again = [second.step(t[k], h, a[k]) for k in range(30, 60)]
    assert np.array_equal(bits(np.array(again)), bits(np.array(uninterrupted)))

    first.fmu.setFMUstate(state)
    rerun = [first.step(t[k], h, a[k]) for k in range(30, 60)]
    assert np.array_equal(bits(np.array(rerun)), bits(np.array(uninterrupted)))
    first.fmu.freeFMUstate(state)
    second.fmu.freeFMUstate(restored)
    first.close()
    second.close()


def expect_error(slave, call, text, status=fmi2Error):
    with pytest.raises(FMICallException) as e:
        call()
    assert e.value.status == status
    assert text in slave.last(), slave.messages


def test_wrong_order_and_bad_values_are_errors_and_the_process_survives(slave):
    fmu, vr = slave.fmu, slave.vr
    expect_error(slave, lambda: fmu.doStep(0.0, 0.01), "fmi2DoStep: not allowed in state instantiated")
    fmu.reset()
    expect_error(slave, lambda: fmu.exitInitializationMode(), "not allowed in state instantiated")
    fmu.reset()
    slave.start()
    expect_error(slave, lambda: fmu.setReal([vr["a_x"]], [float("nan")]), "a_x = NaN: NaN is not a finite number")
    fmu.reset()
    slave.start()
    expect_error(slave, lambda: fmu.getReal([12345]), "no Real variable has value reference 12345")
    fmu.reset()
    slave.start()
    expect_error(slave, lambda: fmu.setReal([vr["fill_height"]], [1.0]), "fill_height is a fixed parameter")
    fmu.reset()
    slave.start()
    expect_error(slave, lambda: fmu.doStep(1.0, 0.01), "currentCommunicationPoint = 1 s, but the instance is at t = 0 s")
    fmu.reset()
    slave.start()
    expect_error(slave, lambda: fmu.doStep(0.0, -0.01), "communicationStepSize = -0.01")
    fmu.reset()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr["fill_height"]], [3.5])
    expect_error(slave, lambda: fmu.exitInitializationMode(), "fill_height = 3.5: must be > 0 and < tank.height = 3")
    fmu.reset()
    slave.start()
    assert len(slave.step(0.0, 0.01, 0.1)) == len(outputs_of(slave.md))
    assert all(category == "logStatusError" for status, category, _ in slave.messages if status == fmi2Error)


def test_log_all_reports_steps_and_termination_and_discard_has_its_category(slave):
    """logAll is what its description says: information on initialisation, every step and termination;
    an fmi2Discard (here a status this FMU cannot report) is logged as logStatusDiscard."""
    slave.fmu.setDebugLogging(True, ["logAll"])
    slave.start()
    for k in range(3):
        slave.step(k * 0.01, 0.01, 0.1)
    slave.fmu.terminate()
    assert slave.messages == [
        (fmi2OK, "logAll", "initialised at t = 0 s"),
        (fmi2OK, "logAll", "stepped from t = 0 s to t = 0.01 s"),
        (fmi2OK, "logAll", "stepped from t = 0.01 s to t = 0.02 s"),
        (fmi2OK, "logAll", "stepped from t = 0.02 s to t = 0.03 s"),
        (fmi2OK, "logAll", "terminated at t = 0.03 s"),
    ]
    expect_error(slave, lambda: slave.fmu.getRealStatus(0), "status fmi2DoStepStatus is not available", fmi2Discard)
    assert slave.messages[-1][:2] == (fmi2Discard, "logStatusDiscard")


def test_auto_logs_its_choice_and_warns_when_the_tolerance_is_out_of_reach(md, unzipdir):
    """Method auto says what it chose when initialisation ends (debug logging on); a tolerance from
    fmi2SetupExperiment that no model reaches makes fmi2ExitInitializationMode return fmi2Warning and
    log why even with debug logging off (the most accurate model still runs); the default does not."""
    method = next(t for t in md.typeDefinitions if t.name == "Method")
    auto = 1 + [i.name for i in method.items].index("auto")
    for logging, tolerance, status, texts in [
        (True, None, fmi2OK, ["method auto → linear (auto.tolerance's tolerance): amplitude 0.020 m", "≤ tolerance 2.000e-1; linear"]),
        (False, None, None, []),
        (False, 1e-4, fmi2Warning, ["(fmi2SetupExperiment's tolerance)", "warning: no model on offer reaches the tolerance"]),
    ]:
        s = Slave(md, unzipdir)
        try:
            s.fmu.setDebugLogging(logging, [])
            s.fmu.setupExperiment(tolerance=tolerance, startTime=0.0)
            s.fmu.enterInitializationMode()
            s.fmu.setInteger([s.vr["method"]], [auto])
            s.fmu.setReal([s.vr["auto.expected_amplitude"]], [0.02])
            returned = s.fmu.exitInitializationMode()
            assert returned == (fmi2OK if status is None else status), (returned, s.messages)
            if status is None:
                assert s.messages == [], s.messages
            else:
                got_status, _, message = s.messages[-1]
                assert got_status == status and "initialised at t = 0 s" in message, s.messages
                assert all(t in message for t in texts), message
            assert len(s.step(0.0, 0.01, 0.1)) == len(outputs_of(md))
        finally:
            s.close()


def test_two_instances_with_different_fills_give_their_own_results(md, unzipdir, library_run):
    t, a = record(101)
    fills = [1.0, 2.4]
    slaves = [Slave(md, unzipdir, name=f"fill{f}") for f in fills]
    for s, f in zip(slaves, fills):
        s.start({**START, "fill_height": f})
    results = [[s.outputs()] for s in slaves]
    for k in range(len(t) - 1):  # interleaved
        for s, r in zip(slaves, results):
            r.append(s.step(t[k], t[k + 1] - t[k], a[k]))
    names = outputs_of(md)
    for f, r, s in zip(fills, results, slaves):
        reference = library_run({**SCENE, "fill_height": f}, t, a)
        got = np.array(r)
        for j, n in enumerate(names):
            assert np.array_equal(bits(got[:, j]), bits(reference[n])), (f, n)
        s.close()
    assert not np.array_equal(np.array(results[0]), np.array(results[1])), "the fills give different results"


def modal_wall_response(length, fill, omega, zeta, modes=16):
    """Complex η(x = L) per unit a_x/g under a_x = A·e^{iΩt} for the linear modal model: the odd modes
    n = 1, 3, … obey q̈ + 2ζω q̇ + ω² q = (ω²/g)·4L/(n²π²)·a_x with ω² = g k tanh(k H), k = nπ/L, and
    cos(k L) = −1 at the right wall; the modes not kept respond quasi-statically, −(L/2 − Σ 4L/(n²π²)).
    Ω = 0 gives the exact static tilt −L/2 per unit a_x/g."""
    total, shares = 0j, 0.0
    for j in range(modes):
        n = 2 * j + 1
        k = n * math.pi / length
        w2 = G * k * math.tanh(k * fill)
        share = 4 * length / (n * math.pi) ** 2
        shares += share
        total += -share * w2 / (w2 - omega**2 + 2j * zeta * math.sqrt(w2) * omega)
    return total - (length / 2 - shares)


def run_linear(slave, values, a_of_t, t_end, h):
    slave.start({"method": LINEAR, **values})
    names = outputs_of(slave.md)
    rows, k = [], 0
    while k * h < t_end:
        rows.append((k * h + h, *slave.step(k * h, h, a_of_t(k * h))))
        k += 1
    return np.array(rows, dtype=[("time", np.float64)] + [(n, np.float64) for n in names])


def test_linear_constant_acceleration_tilts_the_surface_statically(slave):
    """a_x ramped in slowly to a0 and held: the surface settles to the tilted static one,
    η(L) = −a0 L/(2g) (the kept modes plus the quasi-static rest), η(0) = −η(L), and the net horizontal
    force is the liquid's inertia, −m a0."""
    L, H, a0 = 3.0, 1.5, 0.3
    r = run_linear(slave, {"fill_height": H, "linear.damping_ratio": 0.1}, lambda t: a0 * min(1.0, t / 5.0), 40.0, 0.02)
    final = r[-1]
    expected = a0 / G * modal_wall_response(L, H, 0.0, 0.0).real
    assert abs(final["eta_right"] - expected) < 1e-3 * abs(expected), (final["eta_right"], expected)
    assert abs(final["eta_left"] + expected) < 1e-3 * abs(expected)
    assert abs(expected - (-a0 * L / (2 * G))) < 1e-12, "the exact tilt"
    mass = 1000.0 * L * H * 1.0
    assert abs(final["force_net_x"] + mass * a0) < 1e-3 * mass * a0, final["force_net_x"]


def test_linear_harmonic_steady_amplitude_is_the_modal_response(slave):
    """Under a_x = A sin(Ωt), once the start transient has decayed, the right-wall elevation oscillates
    with amplitude |Σ_n H_n(Ω)|·A/g (see modal_wall_response)."""
    L, H, A, zeta = 3.0, 1.5, 0.05 * G, 0.1
    w1 = math.sqrt(G * math.pi / L * math.tanh(math.pi / L * H))
    omega = 0.7 * w1
    r = run_linear(slave, {"fill_height": H, "linear.damping_ratio": zeta}, lambda t: A * math.sin(omega * t), 50.0, 0.01)
    steady = r[r["time"] > 35.0]["eta_right"]
    amplitude = (steady.max() - steady.min()) / 2
    expected = abs(modal_wall_response(L, H, omega, zeta)) * A / G
    assert abs(amplitude - expected) < 2e-3 * expected, (amplitude, expected)
