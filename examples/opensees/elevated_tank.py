"""The elevated tank of elevated_tank.toml stepped by fmpy, against the design shortcut that treats
the liquid as a rigid mass; prints what an engineer reads off and draws one plot.

    python examples/opensees/elevated_tank.py [SYSTEM.toml] [--algorithm iterative] [--stop 20]
                                              [--plot out/elevated_tank.svg] [--json out/elevated_tank.json]

Build the FMUs first (`slosh fmu`, `python examples/opensees/build_fmu.py`). Two runs of the
structure FMU (OpenSees) under the file's ground motion:

- coupled: the tank FMU on the structure, as the file says (examples/fmpy_coupled.py repeats the
  master's algorithms, so `slosh cosim` on the same file gives the same numbers);
- rigid liquid: the structure alone, the liquid's mass ρLHW rigidly attached at H/2 above the top
  (parameters liquid_mass, liquid_height): no sloshing, no impulsive/convective split.

matplotlib is optional: without it the plot is skipped with a message.
"""

import argparse
import copy
import json
import shutil
import sys
import tomllib
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "examples"))
import fmpy_coupled  # noqa: E402

TANK_DEFAULTS = {"tank.length": 3.0, "tank.width": 1.0, "fill_height": 2.0, "fluid.density": 1000.0}


def structure_and_tank(spec):
    """The names of the structure (the FMU with input F_fluid) and of the tank (with input a_x)."""
    inputs = [c["to"].split(".", 1) for c in spec["connection"]]
    structure = next(n for n, v in inputs if v == "F_fluid")
    tank = next(n for n, v in inputs if v == "a_x")
    return structure, tank


def rigid_liquid(spec):
    """The system without the tank: the structure carrying the liquid as a rigid mass at H/2."""
    structure, tank = structure_and_tank(spec)
    rigid = copy.deepcopy(spec)
    tank_spec = next(f for f in spec["fmu"] if f["name"] == tank)
    p = {**TANK_DEFAULTS, **tank_spec.get("parameters", {})}
    mass = p["fluid.density"] * p["tank.length"] * p["fill_height"] * p["tank.width"]
    rigid["fmu"] = [copy.deepcopy(f) for f in spec["fmu"] if f["name"] == structure]
    rigid["fmu"][0]["parameters"] = {**rigid["fmu"][0].get("parameters", {}), "liquid_mass": mass,
                                     "liquid_height": 0.5 * p["fill_height"]}
    rigid["connection"] = []
    rigid["algorithm"] = "jacobi"
    rigid["output"] = {"variables": [f"{structure}.{v}" for v in ("u_top", "drift", "base_shear", "base_moment")]}
    return rigid, mass


def run(system, algorithm=None, stop=None, work=None):
    """Both runs; returns {"coupled": {column: array}, "rigid": {…}, "liquid_mass": kg, names}."""
    system = Path(system)
    spec = tomllib.loads(system.read_text())
    if stop is not None:
        spec["stop"] = stop
    structure, tank = structure_and_tank(spec)
    spec["output"] = {"variables": [f"{structure}.{v}" for v in
                                    ("u_top", "drift", "a_top", "base_shear", "base_moment", "hinge_rotation")]
                      + [f"{tank}.{v}" for v in ("eta_left", "eta_right", "force_net_x", "moment_base")]}
    work = Path(work or ROOT / "out" / "elevated_tank_fmus")
    names, rows = fmpy_coupled.run(system, work / "coupled", algorithm, spec=spec)
    coupled = {n: rows[:, k] for k, n in enumerate(names)}
    rigid_spec, mass = rigid_liquid(spec)
    names, rows = fmpy_coupled.run(system, work / "rigid", spec=rigid_spec)
    rigid = {n: rows[:, k] for k, n in enumerate(names)}
    return {"coupled": coupled, "rigid": rigid, "liquid_mass": mass, "structure": structure, "tank": tank,
            "iterations": list(fmpy_coupled.run.iterations)}


def summary(result):
    """The figures an engineer reads off, as a dict (SI units)."""
    s, t = result["structure"], result["tank"]
    c, r = result["coupled"], result["rigid"]
    peak = lambda x: float(np.abs(x).max())
    return {
        "peak_base_shear_coupled_N": peak(c[f"{s}.base_shear"]),
        "peak_base_shear_rigid_liquid_N": peak(r[f"{s}.base_shear"]),
        "peak_base_moment_coupled_Nm": peak(c[f"{s}.base_moment"]),
        "peak_base_moment_rigid_liquid_Nm": peak(r[f"{s}.base_moment"]),
        "peak_top_displacement_coupled_m": peak(c[f"{s}.u_top"]),
        "peak_top_displacement_rigid_liquid_m": peak(r[f"{s}.u_top"]),
        "peak_drift_coupled": peak(c[f"{s}.drift"]),
        "peak_drift_rigid_liquid": peak(r[f"{s}.drift"]),
        "peak_hinge_rotation_coupled_rad": peak(c[f"{s}.hinge_rotation"]),
        "peak_wave_height_m": max(peak(c[f"{t}.eta_left"]), peak(c[f"{t}.eta_right"])),
        "peak_liquid_force_N": peak(c[f"{t}.force_net_x"]),
        "liquid_mass_kg": result["liquid_mass"],
    }


def print_summary(figures):
    f = figures
    ratio = lambda a, b: f"{a / b:.2f}" if b else "–"
    print(f"liquid {f['liquid_mass_kg'] / 1000:.2f} t; peak values, coupled (sloshing liquid) | liquid as a rigid mass | ratio")
    print(f"  base shear        {f['peak_base_shear_coupled_N'] / 1e3:9.2f} kN   | {f['peak_base_shear_rigid_liquid_N'] / 1e3:9.2f} kN   | "
          f"{ratio(f['peak_base_shear_coupled_N'], f['peak_base_shear_rigid_liquid_N'])}")
    print(f"  overturning moment{f['peak_base_moment_coupled_Nm'] / 1e3:9.1f} kN·m | {f['peak_base_moment_rigid_liquid_Nm'] / 1e3:9.1f} kN·m | "
          f"{ratio(f['peak_base_moment_coupled_Nm'], f['peak_base_moment_rigid_liquid_Nm'])}")
    print(f"  top displacement  {f['peak_top_displacement_coupled_m'] * 1e3:9.2f} mm   | {f['peak_top_displacement_rigid_liquid_m'] * 1e3:9.2f} mm   | "
          f"{ratio(f['peak_top_displacement_coupled_m'], f['peak_top_displacement_rigid_liquid_m'])}")
    print(f"  top drift ratio   {f['peak_drift_coupled'] * 100:9.3f} %    | {f['peak_drift_rigid_liquid'] * 100:9.3f} %")
    print(f"  sloshing wave height at the walls {f['peak_wave_height_m']:.3f} m; base hinge rotation "
          f"{f['peak_hinge_rotation_coupled_rad'] * 1e3:.3f} mrad")


def plot(result, path):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    s, t = result["structure"], result["tank"]
    c, r = result["coupled"], result["rigid"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    axes[0].plot(c["time"], c[f"{s}.base_shear"] / 1e3, label="coupled (sloshing liquid)", lw=0.9)
    axes[0].plot(r["time"], r[f"{s}.base_shear"] / 1e3, label="liquid as a rigid mass", lw=0.9, alpha=0.8)
    axes[0].set_ylabel("base shear [kN]")
    axes[0].legend(loc="upper right", fontsize=8)
    axes[1].plot(c["time"], c[f"{s}.base_moment"] / 1e3, lw=0.9)
    axes[1].plot(r["time"], r[f"{s}.base_moment"] / 1e3, lw=0.9, alpha=0.8)
    axes[1].set_ylabel("overturning moment [kN·m]")
    axes[2].plot(c["time"], c[f"{t}.eta_left"], lw=0.9, label="η left wall")
    axes[2].plot(c["time"], c[f"{s}.u_top"] * 10, lw=0.9, label="top displacement × 10")
    axes[2].set_ylabel("[m]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(loc="upper right", fontsize=8)
    fig.suptitle("Elevated tank on an OpenSees shaft, Kobe SHI000 × 0.5: coupled vs rigid liquid")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    print(f"plot: {path}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("system", nargs="?", default=str(HERE / "elevated_tank.toml"))
    p.add_argument("--algorithm", choices=["jacobi", "gauss-seidel", "iterative"], help="default: the file's")
    p.add_argument("--stop", type=float, help="default: the file's")
    p.add_argument("--plot", default=str(ROOT / "out" / "elevated_tank.svg"))
    p.add_argument("--json", default=str(ROOT / "out" / "elevated_tank.json"))
    args = p.parse_args()
    work = ROOT / "out" / "elevated_tank_fmus"
    result = run(args.system, args.algorithm, args.stop, work)
    shutil.rmtree(work, ignore_errors=True)
    figures = summary(result)
    print_summary(figures)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(figures, indent=1) + "\n")
    print(f"figures: {args.json}")
    plot(result, args.plot)


if __name__ == "__main__":
    main()
