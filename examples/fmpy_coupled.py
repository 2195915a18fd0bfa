"""The coupled system of examples/coupled_system.toml, stepped by hand with fmpy (Jacobi, same step).

    python examples/fmpy_coupled.py [examples/coupled_system.toml] [--csv out/fmpy_coupled.csv]

It reads the same system file as the Rust master (`slosh cosim examples/coupled_system.toml`) and
repeats the master's Jacobi algorithm call for call, so that the two give the same numbers:

- initialisation: fmi2SetupExperiment(start, stop), enter initialisation mode, set the parameters, set
  every source-driven input to its value at `start`, exit initialisation mode, read the outputs;
- each step [t, t + h] (t = start + k h, the last one ending exactly at `stop`): every input driven by a
  source gets its value at t and, as fmi2SetRealInputDerivatives, the secant slope to its value at t + h
  (the FMUs declare canInterpolateInputs); every connected input gets the producer's output at t, held
  (slope 0; an input that is not a Real gets the value alone, a String's too); then every FMU does its
  step, and the outputs are read (every one but the Strings, unless the file names them).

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


def run(system_path, work):
    """Runs the system file's Jacobi coupling; returns (column names, rows as a numpy array)."""
    system_path = Path(system_path)
    base = system_path.parent
    spec = tomllib.loads(system_path.read_text())
    start, stop, h = spec.get("start", 0.0), spec["stop"], spec["step"]
    assert spec.get("algorithm", "jacobi") == "jacobi", "this script repeats the Jacobi algorithm only"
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
    times = grid(start, stop, h)
    for t, t_end in zip(times[:-1], times[1:]):
        held = [nodes[inst].get(var) for (inst, var), _ in connections]
        for name, node in nodes.items():
            vrs, vals, slopes = [], [], []
            for (inst, var), u in sources:
                if inst == name and node.vars[var].type != "Real":
                    node.set(var, u(t))
                elif inst == name:
                    a, b = u(t), u(t_end)
                    vrs.append(node.vr(var))
                    vals.append(a)
                    slopes.append((b - a) / (t_end - t))
            for ((_, _), (inst, var)), y in zip(connections, held):
                if inst == name and node.vars[var].type != "Real":
                    node.set(var, y)
                elif inst == name:
                    vrs.append(node.vr(var))
                    vals.append(y)
                    slopes.append(0.0)
            if vrs:
                node.fmu.setReal(vrs, vals)
                if node.interpolate:
                    node.fmu.setRealInputDerivatives(vrs, [1] * len(vrs), slopes)
        for node in nodes.values():
            node.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_end - t)
        rows.append([t_end] + [value(*r) for r in recorded])
    for node in nodes.values():
        node.fmu.terminate()
        node.fmu.freeInstance()
    return ["time"] + [f"{i}.{v}" for i, v in recorded], np.array(rows)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("system", nargs="?", default=str(ROOT / "examples" / "coupled_system.toml"))
    p.add_argument("--csv", default=str(ROOT / "out" / "fmpy_coupled.csv"))
    args = p.parse_args()
    work = Path(args.csv).parent / "fmpy_coupled_fmus"
    names, rows = run(args.system, work)
    shutil.rmtree(work, ignore_errors=True)
    Path(args.csv).parent.mkdir(parents=True, exist_ok=True)
    with open(args.csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(names)
        w.writerows([[repr(float(x)) for x in r] for r in rows])
    print(f"{len(rows) - 1} steps; results in {args.csv}")


if __name__ == "__main__":
    main()
