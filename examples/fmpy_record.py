"""Simulate the tank FMU under a ground-motion record with fmpy, and plot the response.

    python examples/fmpy_record.py [FMU] [--record records/KOBE_SHI000.csv] [--method linear|nonlinear|seed|delta|auto]
                                   [--fill 2.0] [--stop 20] [--csv out.csv]

The plot goes next to --csv, or to out/fmpy_record.png.

FMU defaults to fmu/slosh_tank.fmu (build it with `slosh fmu`, or
`cargo run --release -- fmu`). The record is a CSV with columns time_s,accel_g
(uniform samples); accelerations are converted with standard gravity 9.80665 m/s² per g.

Input semantics: fmpy sets a_x at every communication point and the FMU holds it over the step. With
the output interval equal to the record's sample interval, a_x is the record's sample at the start of
each step (sample and hold). matplotlib is optional: without it the plot is skipped with a message.
"""

import argparse
import csv
import sys
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

ROOT = Path(__file__).resolve().parents[1]
STANDARD_GRAVITY = 9.80665


def method_items(fmu):
    """The items of the FMU's Method enumeration, name → number, as its modelDescription.xml declares them."""
    md = read_model_description(fmu)
    return {i.name: int(i.value) for t in md.typeDefinitions if t.name == "Method" for i in t.items}


def read_record(path):
    with open(path, newline="", encoding="utf-8-sig") as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["time_s"]) for r in rows])
    a = np.array([float(r["accel_g"]) for r in rows]) * STANDARD_GRAVITY
    return t, a


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("fmu", nargs="?", default=str(ROOT / "fmu" / "slosh_tank.fmu"))
    p.add_argument("--record", default=str(ROOT / "records" / "KOBE_SHI000.csv"))
    p.add_argument("--method", default="linear", help="one of the FMU's methods (linear, nonlinear, seed, delta, auto)")
    p.add_argument("--fill", type=float, default=2.0, help="fill height [m] (tank 3 m x 3 m)")
    p.add_argument("--stop", type=float, default=20.0, help="end time [s] (at most the record's length)")
    p.add_argument("--csv", help="write the results to this CSV file")
    args = p.parse_args()

    if not Path(args.fmu).exists():
        sys.exit(f"{args.fmu} not found: build it with `cargo run --release -- fmu`")
    methods = method_items(args.fmu)
    if args.method not in methods:
        sys.exit(f"--method {args.method}: the FMU's methods are {', '.join(methods)}")
    t, a = read_record(args.record)
    dt = t[1] - t[0]
    stop = min(args.stop, t[-1])
    signals = np.array(list(zip(np.arange(len(t)) * dt, a)), dtype=[("time", np.float64), ("a_x", np.float64)])
    outputs = ["eta_left", "eta_right", "force_net_x", "moment_base", "roof_pressure_max"]
    result = simulate_fmu(
        args.fmu,
        stop_time=stop,
        output_interval=dt,
        input=signals,
        start_values={"fill_height": args.fill, "method": methods[args.method]},
        output=outputs,
    )
    print(f"{len(result)} points to t = {result['time'][-1]:.2f} s ({args.method}, fill {args.fill} m)")
    for name in outputs:
        v = result[name]
        print(f"  max |{name}| = {np.abs(v).max():.6g}")
    if args.csv:
        np.savetxt(args.csv, np.column_stack([result[n] for n in result.dtype.names]), delimiter=",",
                   header=",".join(result.dtype.names), comments="")
        print(f"wrote {args.csv}")

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    ax[0].plot(t[t <= stop], a[t <= stop] / STANDARD_GRAVITY)
    ax[0].set_ylabel("a_x [g]")
    ax[1].plot(result["time"], result["eta_left"], label="left wall")
    ax[1].plot(result["time"], result["eta_right"], label="right wall")
    ax[1].set_ylabel("η [m]")
    ax[1].legend()
    ax[2].plot(result["time"], result["force_net_x"] / 1e3)
    ax[2].set_ylabel("net force x [kN]")
    ax[2].set_xlabel("t [s]")
    fig.suptitle(f"{Path(args.record).stem}: {args.method}, fill {args.fill} m")
    out = Path(args.csv).with_suffix(".png") if args.csv else ROOT / "out" / "fmpy_record.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
