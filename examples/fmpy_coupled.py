"""The coupled system of a system file, stepped by hand with fmpy with the master's algorithms.

    python examples/fmpy_coupled.py [examples/coupled_system.toml] [--algorithm jacobi] [--csv out/fmpy_coupled.csv]

It reads the same system file as the Rust master (`slosh cosim examples/coupled_system.toml`) and
repeats the master's algorithm (src/cosim/algorithm.rs) call for call, so that the two give the same
numbers:

- initialisation: fmi2SetupExperiment(start, stop), enter initialisation mode, set the parameters, set
  every source-driven input to its value at `start`, exit initialisation mode, read the outputs;
- each step [t, t + h] (t = start + k h, the last one ending exactly at `stop`): every input driven by a
  source gets its value at t and, if the FMU declares canInterpolateInputs, as
  fmi2SetRealInputDerivatives the secant slope to its value at t + h;
- `jacobi`: every connected input gets the producer's output at t, held (slope 0; an input that is
  not a Real gets the value alone, a String's too); then every FMU does its step;
- `gauss-seidel`: the FMUs step one after the other in the order of the connections (a loop torn at
  its first FMU in file order); a connected input whose producer has already stepped gets the ramp
  from the value at t to the new one (held at the new one if its FMU cannot interpolate), the others
  the value at t;
- `iterative`: every FMU's state is saved (fmi2GetFMUstate), the Gauss-Seidel sweep is taken with a
  guess of each torn connection's value at t + h, the guesses are updated by Aitken-relaxed
  fixed-point iteration and the FMUs rolled back (fmi2SetFMUstate) until the guesses agree with the
  outputs to the file's `[iteration]` tolerance;
- after each step the outputs are read (every one but the Strings, unless the file names them).

The ground-motion record is read like slosh::records::read reads a CSV (`time_s,accel_g`, values × 9.80665,
dt = (t_last − t_0)/(n − 1)) and interpolated like slosh::records::Record::at.
"""

import argparse
import csv
import math
import shutil
import tomllib
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[1]
STANDARD_GRAVITY = 9.80665


class Record:
    """A uniformly sampled record [m/s²], interpolated as slosh::records::Record::at does."""

    def __init__(self, path, scale=1.0):
        with open(path, newline="", encoding="utf-8-sig") as f:
            rows = list(csv.reader(f))
        header = [h.strip() for h in rows[0]]
        times = [float(r[0]) for r in rows[1:]]
        factor = STANDARD_GRAVITY if header[1].endswith("_g") else 1.0
        self.values = [float(r[1]) * factor * scale for r in rows[1:]]
        self.dt = (times[-1] - times[0]) / (len(times) - 1)

    def at(self, t):
        if t != t or t < 0.0 or not self.values:
            return 0.0
        s = t / self.dt
        i = math.floor(s)
        n = len(self.values)
        if i + 1 >= n:
            return self.values[i] if i + 1 == n and s == i else 0.0
        f = s - i
        return self.values[i] + f * (self.values[i + 1] - self.values[i])


def grid(start, stop, h):
    n = max(math.ceil((stop - start) / h * (1.0 - 1e-12)), 1)
    return [stop if k == n else start + k * h for k in range(n + 1)]


def signal(source, base):
    if "record" in source:
        r = source["record"]
        return Record(base / r["path"], r.get("scale", 1.0)).at
    if "constant" in source:
        return lambda t, c=source["constant"]: c
    if "harmonic" in source:
        h = source["harmonic"]
        return lambda t: h.get("offset", 0.0) + h["amplitude"] * math.sin(2 * math.pi * h["frequency"] * t + h.get("phase", 0.0))
    raise ValueError(f"unsupported source {source}")


class Node:
    def __init__(self, spec, base, work):
        path = base / spec["path"]
        self.name = spec["name"]
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.dir = extract(str(path), unzipdir=str(work / self.name))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=self.name,
        )
        self.interpolate = bool(self.md.coSimulation.canInterpolateInputs)
        self.parameters = spec.get("parameters", {})

    def vr(self, name):
        return self.vars[name].valueReference

    def _typed(self, name, action):
        kind = {"Enumeration": "Integer"}.get(self.vars[name].type, self.vars[name].type)
        return getattr(self.fmu, action + kind)

    def get(self, name):
        """The variable's value, of its type (an Enumeration as an Integer; fmpy gives a String as bytes)."""
        value = self._typed(name, "get")([self.vr(name)])[0]
        return value.decode() if isinstance(value, bytes) else value

    def set(self, name, value):
        """Sets the variable; a source's number becomes its type's value (an Integer's, a Boolean's)."""
        kind = self.vars[name].type
        value = int(value) if kind in ("Integer", "Enumeration") else bool(value) if kind == "Boolean" else value
        self._typed(name, "set")([self.vr(name)], [value])

    def set_parameters(self):
        for name, value in self.parameters.items():
            v = self.vars[name]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(value)])
            elif v.type == "Enumeration":
                item = value if isinstance(value, int) else next(
                    int(i.value) for i in v.declaredType.items if i.name == value
                )
                self.fmu.setInteger([v.valueReference], [item])
            elif v.type == "Integer":
                self.fmu.setInteger([v.valueReference], [int(value)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(value)])
            else:
                self.fmu.setString([v.valueReference], [str(value)])


def order(names, connections):
    """The master's Gauss-Seidel order: along the connections; in a loop, the first in file order."""
    done, result = set(), []
    while len(result) < len(names):
        waiting = lambda i: any(to[0] == i and frm[0] != i and frm[0] not in done for frm, to in connections)
        i = next((n for n in names if n not in done and not waiting(n)), None) or next(n for n in names if n not in done)
        done.add(i)
        result.append(i)
    return result


ITERATION = {"tolerance": 1e-10, "absolute_tolerance": 1e-9, "max_iterations": 50, "relaxation": 0.5}


def run(system_path, work, algorithm=None, spec=None):
    """Runs the system file's coupling (its `algorithm`, or the one given); returns (column names, rows
    as a numpy array). `spec`, if given, is the system read from a file in the folder of
    `system_path` (and edited). The iterative algorithm's iteration counts are in run.iterations."""
    system_path = Path(system_path)
    base = system_path.parent
    spec = spec if spec is not None else tomllib.loads(system_path.read_text())
    start, stop, h = spec.get("start", 0.0), spec["stop"], spec["step"]
    algorithm = algorithm or spec.get("algorithm", "jacobi")
    assert algorithm in ("jacobi", "gauss-seidel", "iterative"), algorithm
    settings = {**ITERATION, **spec.get("iteration", {})}
    nodes = {s["name"]: Node(s, base, Path(work)) for s in spec["fmu"]}
    split = lambda dotted: dotted.split(".", 1)
    sources = [(split(s["to"]), signal(s, base)) for s in spec.get("source", [])]
    connections = [(split(c["from"]), split(c["to"])) for c in spec.get("connection", [])]
    recorded = spec.get("output", {}).get("variables") or [
        f"{n}.{v.name}"
        for n, node in nodes.items()
        for v in node.md.modelVariables
        if v.causality == "output" and v.type != "String"
    ]
    recorded = [split(r) for r in recorded]

    for node in nodes.values():
        node.fmu.instantiate()
        node.fmu.setupExperiment(startTime=start, stopTime=stop)
        node.fmu.enterInitializationMode()
        node.set_parameters()
    for (inst, var), u in sources:
        nodes[inst].set(var, u(start))
    for node in nodes.values():
        node.fmu.exitInitializationMode()

    def value(inst, var):
        return float(nodes[inst].get(var))

    rows = [[start] + [value(*r) for r in recorded]]
    names = list(nodes)
    sequence = order(names, connections) if algorithm != "jacobi" else names
    position = {n: k for k, n in enumerate(sequence)}
    torn = [position[frm[0]] >= position[to[0]] for frm, to in connections]
    scale = [0.0] * len(connections)
    run.iterations = [0, 0]

    def set_inputs(name, t, t_end, start_values, end_values):
        """Sets the inputs of FMU `name` over [t, t_end]: connection c from start_values[c] to
        end_values[c] (None: held at the start)."""
        node = nodes[name]
        vrs, vals, slopes = [], [], []
        for (inst, var), u in sources:
            if inst == name and node.vars[var].type != "Real":
                node.set(var, u(t))
            elif inst == name:
                a, b = u(t), u(t_end)
                vrs.append(node.vr(var))
                vals.append(a)
                slopes.append((b - a) / (t_end - t))
        for c, ((_, _), (inst, var)) in enumerate(connections):
            if inst != name:
                continue
            y0 = start_values[c]
            y1 = y0 if end_values is None else end_values[c]
            if node.vars[var].type != "Real":
                node.set(var, y1)
            elif node.interpolate:
                vrs.append(node.vr(var))
                vals.append(y0)
                slopes.append((y1 - y0) / (t_end - t))
            else:
                vrs.append(node.vr(var))
                vals.append(y1)
                slopes.append(0.0)
        if vrs:
            node.fmu.setReal(vrs, vals)
            if node.interpolate:
                node.fmu.setRealInputDerivatives(vrs, [1] * len(vrs), slopes)

    def sweep(t, t_end, start_values, guess):
        """One Gauss-Seidel sweep; returns each connection's new value."""
        new = list(start_values)
        for name in sequence:
            ends = [guess[c] if torn[c] else new[c] for c in range(len(connections))]
            set_inputs(name, t, t_end, start_values, ends)
            nodes[name].fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_end - t)
            for c, ((inst, var), _) in enumerate(connections):
                if inst == name:
                    new[c] = nodes[inst].get(var)
        return new

    def iterate(t, t_end, start_values):
        states = {name: node.fmu.getFMUstate() for name, node in nodes.items()}
        real = [nodes[frm[0]].vars[frm[1]].type == "Real" for frm, _ in connections]
        guess, omega, previous = list(start_values), settings["relaxation"], None
        cut = [c for c in range(len(connections)) if torn[c]]
        for iteration in range(1, settings["max_iterations"] + 1):
            new = sweep(t, t_end, start_values, guess)
            residual = [new[c] - guess[c] for c in cut]
            worst = None
            for j, c in enumerate(cut):
                scale[c] = max(scale[c], abs(new[c]), abs(guess[c]))
                excess = abs(residual[j]) - (settings["absolute_tolerance"] + settings["tolerance"] * scale[c])
                if excess > 0.0 and (worst is None or excess > worst[1]):
                    worst = (j, excess)
            if worst is None:
                run.iterations = [run.iterations[0] + iteration, max(run.iterations[1], iteration)]
                break
            if iteration == settings["max_iterations"]:
                raise RuntimeError(f"the iterative coupling did not converge at t = {t}")
            if previous is not None:
                dr = [(j, residual[j] - previous[j]) for j in range(len(cut)) if real[cut[j]]]
                denominator = sum(d * d for _, d in dr)
                if denominator > 0.0:
                    omega = -omega * sum(previous[j] * d for j, d in dr) / denominator
            for j, c in enumerate(cut):
                guess[c] += omega * residual[j] if real[c] else residual[j]
            previous = residual
            for name, node in nodes.items():
                node.fmu.setFMUstate(states[name])
        for name, node in nodes.items():
            node.fmu.freeFMUstate(states[name])

    times = grid(start, stop, h)
    for t, t_end in zip(times[:-1], times[1:]):
        held = [nodes[inst].get(var) for (inst, var), _ in connections]
        if algorithm == "jacobi":
            for name in names:
                set_inputs(name, t, t_end, held, None)
            for node in nodes.values():
                node.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_end - t)
        elif algorithm == "gauss-seidel":
            sweep(t, t_end, held, held)
        else:
            iterate(t, t_end, held)
        rows.append([t_end] + [value(*r) for r in recorded])
    for node in nodes.values():
        node.fmu.terminate()
        node.fmu.freeInstance()
    return ["time"] + [f"{i}.{v}" for i, v in recorded], np.array(rows)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("system", nargs="?", default=str(ROOT / "examples" / "coupled_system.toml"))
    p.add_argument("--algorithm", choices=["jacobi", "gauss-seidel", "iterative"], help="default: the file's")
    p.add_argument("--csv", default=str(ROOT / "out" / "fmpy_coupled.csv"))
    args = p.parse_args()
    work = Path(args.csv).parent / "fmpy_coupled_fmus"
    names, rows = run(args.system, work, args.algorithm)
    shutil.rmtree(work, ignore_errors=True)
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        w.writerows([[repr(float(x)) for x in r] for r in rows])
    print(f"{len(rows) - 1} steps; results in {args.csv}")


if __name__ == "__main__":
    main()
