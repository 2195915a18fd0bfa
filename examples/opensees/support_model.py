"""An elevated tank's support modelled in OpenSeesPy: the structure under the tank FMU.

A 2-D frame (x horizontal, y up; three DOFs per node: u_x, u_y, θ_z counter-clockwise) of elastic
beam-columns from the ground (y = 0) to the tank's base (y = height):

- kind "shaft": a cantilever (a reinforced-concrete shaft), its top free to rotate, so the liquid's
  overturning moment bends it; optionally a plastic hinge at its base, where a designer puts it: a
  zero-length rotational spring with a bilinear (Steel01) moment-rotation law, yielding at
  `hinge_yield_moment` [N·m] (0: no hinge, the base is fixed);
- kind "guided": the top's rotation is held (a frame whose beam is rigid): with `shaft_mass = 0` it is
  the single-degree-of-freedom support of `slosh_support.fmu`, k = 12 EI/height³.

The tank's dry mass `top_mass` [kg] (and rotary inertia `top_inertia` [kg·m²]) sits at the top node,
the shaft's own mass `shaft_mass` [kg/m] is lumped at the nodes. Damping is stiffness-proportional
(Rayleigh, β K with β = 2ζ/ω₁ of the dry structure), so the damping forces, like the elastic ones, go
through the shaft to the ground. Gravity and P-Δ are left out (a tank's weight on its shaft is a
static load the liquid's dynamics does not change).

The motion is relative to the ground (the "relative formulation"): the ground acceleration a_g
[m/s²] loads every mass m_i with −m_i a_g; the liquid's force F_fluid [N] and moment M_fluid [N·m]
on the tank (the tank FMU's force_net_x and moment_base, the moment about the tank's base centre,
counter-clockwise) load the top node. Newmark's average-acceleration rule (γ = ½, β = ¼:
unconditionally stable, second order) steps it, with Newton iterations for the hinge.

`liquid_mass` > 0 adds the liquid as a rigid mass, its centre `liquid_height` [m] above the top,
rigidly linked to it: the design shortcut "liquid as a rigid mass" to set beside the coupled run.

Rollback: OpenSees keeps one committed state; `save()` writes the domain (nodes, elements,
materials with their committed history, loads, time) to OpenSees's File database under a commit tag
(`ops.database("File", …)`, `ops.save(tag)`) and `restore(tag)` reads it back (`ops.restore(tag)`,
then a new analysis — integrator, DOF numbering — over the restored nodes: the old one holds
pointers to the nodes the restore replaced, and a second restore of the same state crashed). A state saved
before the first analysis step is restored by rebuilding the model (OpenSees's restore of a domain
that has never been analysed gives a different next step). Restoring and stepping on gives bitwise
the outputs of the run that never went back (tests/python/test_opensees.py).
"""

import ctypes
import json
import math
import os
import shutil
import sys
import tempfile
from dataclasses import asdict, dataclass, fields
from pathlib import Path

BLAS_VARIABLE = "OPENSEES_BLAS"


def import_opensees():
    """openseespy.opensees, loading the BLAS its bundled LAPACK needs if the system has none.

    openseespy's liblapack wants `libblas.so.3`; on a machine without it (Debian: the libblas3
    package), the file named by $OPENSEES_BLAS, or the one .ci/run unpacks into .venv/blas, is
    loaded first with its symbols global. The error says which was tried."""
    try:
        import openseespy.opensees as ops

        return ops
    except ImportError:
        raise
    except Exception as first:  # openseespy raises RuntimeError when its library does not load
        found = find_blas()
        if found is None:
            raise RuntimeError(
                f"openseespy does not load ({first}): its LAPACK needs libblas.so.3. Install libblas3, or unpack it "
                f"(apt-get download libblas3 && dpkg -x libblas3_*.deb DIR) and set {BLAS_VARIABLE}="
                "DIR/usr/lib/x86_64-linux-gnu/blas/libblas.so.3 (bash .ci/run does this into .venv/blas)"
            ) from first
        ctypes.CDLL(found, mode=ctypes.RTLD_GLOBAL)
        for name in [m for m in sys.modules if m.startswith("openseespy")]:
            del sys.modules[name]
        import openseespy.opensees as ops

        return ops


def find_blas():
    """The libblas.so.3 to load for openseespy: $OPENSEES_BLAS, or .venv/blas/libblas.so.3 of this
    Python's prefix, of $VIRTUAL_ENV or of the repository this file is in; None if none exists."""
    candidates = [os.environ.get(BLAS_VARIABLE, "")]
    candidates += [str(Path(p) / "blas" / "libblas.so.3") for p in (sys.prefix, os.environ.get("VIRTUAL_ENV", "")) if p]
    here = Path(__file__).resolve().parent
    candidates += [str(p / ".venv" / "blas" / "libblas.so.3") for p in (here, *here.parents)]
    return next((str(Path(c).resolve()) for c in candidates if c and Path(c).is_file()), None)


@dataclass
class SupportParameters:
    """The structure; SI units. The defaults: a 10 m shaft carrying 5 t, dry period 0.4 s."""

    kind: str = "shaft"
    height: float = 10.0
    elements: int = 4
    EI: float = 4.112335167e8
    EA: float = 1.0e11
    shaft_mass: float = 0.0
    top_mass: float = 5000.0
    top_inertia: float = 0.0
    damping_ratio: float = 0.02
    hinge_yield_moment: float = 0.0
    hinge_stiffness: float = 0.0
    hinge_hardening: float = 0.02
    substeps: int = 2
    liquid_mass: float = 0.0
    liquid_height: float = 0.0

    def check(self):
        problems = []
        if self.kind not in ("shaft", "guided"):
            problems.append(f"kind = {self.kind!r}: must be 'shaft' or 'guided'")
        for name in ("height", "EI", "EA", "top_mass"):
            if not getattr(self, name) > 0:
                problems.append(f"{name} = {getattr(self, name)}: must be > 0")
        for name in ("shaft_mass", "top_inertia", "hinge_yield_moment", "hinge_stiffness", "liquid_mass", "liquid_height"):
            if not getattr(self, name) >= 0:
                problems.append(f"{name} = {getattr(self, name)}: must be ≥ 0")
        if not 0 <= self.damping_ratio < 1:
            problems.append(f"damping_ratio = {self.damping_ratio}: must be ≥ 0 and < 1")
        if not 0 <= self.hinge_hardening < 1:
            problems.append(f"hinge_hardening = {self.hinge_hardening}: must be ≥ 0 and < 1")
        if int(self.elements) < 1 or int(self.substeps) < 1:
            problems.append("elements and substeps must be ≥ 1")
        if self.kind == "guided" and self.hinge_yield_moment > 0:
            problems.append("a hinge needs kind = 'shaft'")
        if problems:
            raise ValueError("; ".join(problems))

    def lateral_stiffness(self):
        """Top stiffness of the elastic shaft [N/m] (fixed base): 3EI/L³ (shaft), 12EI/L³ (guided)."""
        return (3.0 if self.kind == "shaft" else 12.0) * self.EI / self.height**3

    def hinge_k(self):
        """The hinge's elastic rotational stiffness [N·m/rad]: `hinge_stiffness`, or 100 × 3EI/L."""
        return self.hinge_stiffness or 100.0 * 3.0 * self.EI / self.height


GROUND, HINGE_TOP, CG = 1, 2, 1000


class Support:
    """The OpenSees model of the support, one per process (OpenSees has one domain)."""

    def __init__(self, parameters: SupportParameters):
        parameters.check()
        self.p = parameters
        self.ops = import_opensees()
        self.folder = tempfile.mkdtemp(prefix="slosh_opensees_")
        self.tags = 0
        self.build()

    def build(self):
        ops, p = self.ops, self.p
        ops.wipe()
        ops.model("basic", "-ndm", 2, "-ndf", 3)
        n = int(p.elements)
        ops.node(GROUND, 0.0, 0.0)
        ops.fix(GROUND, 1, 1, 1)
        base = GROUND
        if p.hinge_yield_moment > 0:
            ops.node(HINGE_TOP, 0.0, 0.0)
            ops.fix(HINGE_TOP, 1, 1, 0)  # the hinge turns only; its reactions are the shaft's shear
            ops.uniaxialMaterial("Steel01", 1, p.hinge_yield_moment, p.hinge_k(), p.hinge_hardening)
            ops.element("zeroLength", 1, GROUND, HINGE_TOP, "-mat", 1, "-dir", 3)
            base = HINGE_TOP
        self.nodes = [base] + [10 + i for i in range(1, n + 1)]
        self.top = self.nodes[-1]
        dy = p.height / n
        self.masses = {}
        for i, node in enumerate(self.nodes[1:], start=1):
            ops.node(node, 0.0, i * dy)
            m = p.shaft_mass * dy * (0.5 if i == n else 1.0) + (p.top_mass if i == n else 0.0)
            self.masses[node] = m
            ops.mass(node, m, m, p.top_inertia if i == n else 0.0)
        if p.kind == "guided":
            ops.fix(self.top, 0, 0, 1)
        ops.geomTransf("Linear", 1)
        for i in range(n):
            ops.element("elasticBeamColumn", 10 + i, self.nodes[i], self.nodes[i + 1], p.EA, 1.0, p.EI, 1)
        if p.liquid_mass > 0:
            ops.node(CG, 0.0, p.height + p.liquid_height)
            ops.mass(CG, p.liquid_mass, p.liquid_mass, 0.0)
            ops.rigidLink("beam", self.top, CG)
            self.masses[CG] = p.liquid_mass
        self.omega_dry = math.sqrt(p.lateral_stiffness() / (p.top_mass + p.shaft_mass * p.height * 0.25))
        if p.damping_ratio > 0:
            ops.rayleigh(0.0, 2.0 * p.damping_ratio / self.omega_dry, 0.0, 0.0)
        ops.timeSeries("Constant", 1)
        ops.pattern("Plain", 1, 1)
        for node in self.masses:
            ops.load(node, 1.0, 0.0, 0.0)
        self.loaded = list(self.masses)
        # The liquid's force and moment on the tank load the top, in x and θ.
        ops.pattern("Plain", 2, 1)
        ops.load(self.top, 1.0, 0.0, 1.0 if p.kind == "shaft" else 0.0)
        self.parameters()
        self.analysis()
        self.time, self.steps = 0.0, 0
        self.a_g = self.force = self.moment = 0.0

    def analysis(self):
        ops = self.ops
        ops.wipeAnalysis()
        ops.constraints("Transformation")
        ops.numberer("RCM")
        ops.system("BandGen")
        ops.test("NormDispIncr", 1e-12, 50)
        ops.algorithm("Newton")
        ops.integrator("Newmark", 0.5, 0.25)
        ops.analysis("Transient")

    def parameters(self):
        """OpenSees parameters on the nodal loads (they are not saved with the domain: set again
        after a restore)."""
        ops = self.ops
        self.load_parameters = {}
        for k, node in enumerate(self.loaded):
            ops.parameter(k + 1, "loadPattern", 1, "loadAtNode", node, 1)
            self.load_parameters[node] = k + 1
        self.fluid_x = len(self.loaded) + 1
        ops.parameter(self.fluid_x, "loadPattern", 2, "loadAtNode", self.top, 1)
        self.fluid_m = self.fluid_x
        if self.p.kind == "shaft":  # a guided top takes no moment
            self.fluid_m = len(self.loaded) + 2
            ops.parameter(self.fluid_m, "loadPattern", 2, "loadAtNode", self.top, 3)

    def parameter_tags(self):
        return sorted(set(self.load_parameters.values()) | {self.fluid_x, self.fluid_m})

    def set_loads(self, a_g, force, moment):
        ops = self.ops
        for node, tag in self.load_parameters.items():
            ops.updateParameter(tag, -self.masses.get(node, 0.0) * a_g)
        ops.updateParameter(self.fluid_x, force)
        if self.p.kind == "shaft":
            ops.updateParameter(self.fluid_m, moment)

    def step(self, h, a_g, force, moment):
        """Advances by h [s] under the loads a_g, F_fluid, M_fluid held over the step (Newmark uses
        their values at the sub-steps' ends). Raises RuntimeError if OpenSees fails."""
        self.set_loads(a_g, force, moment)
        n = int(self.p.substeps)
        for _ in range(n):
            if self.ops.analyze(1, h / n) != 0:
                raise RuntimeError(f"OpenSees failed to converge in the step from t = {self.time} s")
        self.time += h
        self.steps += 1
        self.a_g, self.force, self.moment = a_g, force, moment

    def outputs(self):
        """a_top (absolute) [m/s²], u_top, v_top (relative to the ground) [m, m/s], θ_top [rad],
        base shear and base moment (on the foundation, +x and counter-clockwise) [N, N·m], hinge
        rotation [rad]."""
        ops = self.ops
        ops.reactions("-dynamic")
        hinge = ops.nodeDisp(HINGE_TOP, 3) if self.p.hinge_yield_moment > 0 else 0.0
        return {
            "a_top": self.a_g + ops.nodeAccel(self.top, 1),
            "u_top": ops.nodeDisp(self.top, 1),
            "v_top": ops.nodeVel(self.top, 1),
            "theta_top": ops.nodeDisp(self.top, 3),
            "base_shear": -sum(ops.nodeReaction(n, 1) for n in self.supports()),
            "base_moment": -sum(ops.nodeReaction(n, 3) for n in self.supports()),
            "hinge_rotation": hinge,
        }

    def supports(self):
        return (GROUND, HINGE_TOP) if self.p.hinge_yield_moment > 0 else (GROUND,)

    # Rollback -----------------------------------------------------------------------------------
    def save(self):
        """The state to come back to: a commit tag of the File database (None before any step)."""
        if self.steps == 0:
            return {"tag": None, "time": 0.0, "steps": 0, "loads": [0.0, 0.0, 0.0]}
        ops = self.ops
        if self.tags == 0:
            ops.database("File", os.path.join(self.folder, "state"))
        self.tags += 1
        for tag in self.parameter_tags():
            ops.remove("parameter", tag)
        ops.save(self.tags)
        self.parameters()
        return {"tag": self.tags, "time": self.time, "steps": self.steps, "loads": [self.a_g, self.force, self.moment]}

    def restore(self, state):
        if state["tag"] is None:
            self.build()
            return
        ops = self.ops
        for tag in self.parameter_tags():
            ops.remove("parameter", tag)
        ops.restore(state["tag"])
        # The restored domain has new nodes: a new analysis, whose Newmark integrator starts from
        # their restored (committed) displacements, velocities and accelerations.
        self.analysis()
        self.parameters()
        self.time, self.steps = state["time"], state["steps"]
        self.a_g, self.force, self.moment = state["loads"]

    def close(self):
        """Wipes the OpenSees domain and removes the database (again: nothing)."""
        if self.folder is not None:
            for tag in self.parameter_tags():
                self.ops.remove("parameter", tag)
            self.ops.wipe()
            shutil.rmtree(self.folder, ignore_errors=True)
            self.folder = None


def parameters_from(values: dict) -> SupportParameters:
    """SupportParameters from a dict of field names (other keys are refused by name)."""
    names = {f.name for f in fields(SupportParameters)}
    unknown = sorted(set(values) - names)
    if unknown:
        raise ValueError(f"unknown support parameters {unknown}; known: {sorted(names)}")
    return SupportParameters(**values)


if __name__ == "__main__":
    print(json.dumps(asdict(SupportParameters()), indent=1))
