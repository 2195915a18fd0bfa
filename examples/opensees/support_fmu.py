"""The OpenSees support (support_model.py) as an FMI 2.0 co-simulation FMU, with pythonfmu.

Build it with `python examples/opensees/build_fmu.py` (→ fmu/opensees_support.fmu). Inputs: the
ground acceleration a_g [m/s²] and the liquid's force F_fluid [N] and moment M_fluid [N·m] on the
tank (the tank FMU's force_net_x and moment_base), held over a communication step. Outputs: the
top's absolute acceleration a_top (→ the tank FMU's a_x), its displacement, velocity and rotation
relative to the ground, the drift ratio, the base shear and overturning moment on the foundation,
and the hinge's rotation.

canGetAndSetFMUstate: fmi2GetFMUstate saves the OpenSees domain to its File database under a new
commit tag and fmi2SetFMUstate restores it (support_model.Support.save/restore): the master's
iterative coupling rolls the structure back like the tank. The state cannot be serialised
(canSerializeFMUstate = false): it lives in the database files of this process.

OpenSees has one domain per process: the FMU is instantiated once per process.
"""

import json
import os
import site
import sys
from pathlib import Path

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

KINDS = {1: "shaft", 2: "guided"}

PARAMETERS = [
    ("height", "m", "Height of the shaft from the ground to the tank's base"),
    ("EI", "N.m2", "Bending stiffness of the shaft"),
    ("EA", "N", "Axial stiffness of the shaft"),
    ("shaft_mass", "kg/m", "Mass of the shaft per unit height, lumped at the nodes"),
    ("top_mass", "kg", "Dry mass of the tank (and whatever moves with its base), at the top node"),
    ("top_inertia", "kg.m2", "Rotary inertia of the dry tank about the top node"),
    ("damping_ratio", "1", "Stiffness-proportional damping ratio at the dry structure's first mode"),
    ("hinge_yield_moment", "N.m", "Yield moment of the plastic hinge at the shaft's base (0: no hinge, fixed base)"),
    ("hinge_stiffness", "N.m/rad", "Elastic rotational stiffness of the hinge (0: 100 x 3EI/height)"),
    ("hinge_hardening", "1", "Post-yield stiffness ratio of the hinge's bilinear (Steel01) law"),
    ("liquid_mass", "kg", "Liquid as a rigid mass rigidly linked to the top (0: none; the coupled tank carries it)"),
    ("liquid_height", "m", "Height of that rigid liquid mass's centre above the top"),
]

OUTPUTS = [
    ("a_top", "m/s2", "Absolute horizontal acceleration of the top, the tank's base (the tank FMU's a_x)"),
    ("u_top", "m", "Horizontal displacement of the top relative to the ground"),
    ("v_top", "m/s", "Horizontal velocity of the top relative to the ground"),
    ("theta_top", "rad", "Rotation of the top, counter-clockwise"),
    ("drift", "1", "Top drift ratio u_top/height"),
    ("base_shear", "N", "Horizontal force of the structure on its foundation, +x (k u + c u' for an SDOF)"),
    ("base_moment", "N.m", "Overturning moment of the structure on its foundation, counter-clockwise"),
    ("hinge_rotation", "rad", "Rotation of the base hinge (0 without one)"),
]


class OpenSeesSupport(Fmi2Slave):
    description = "Elevated tank support in OpenSeesPy: elastic beam-column shaft, optional base hinge"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        from support_model import SupportParameters  # a resource of the FMU

        defaults = SupportParameters()
        self.a_g = self.F_fluid = self.M_fluid = 0.0
        self.kind, self.elements, self.substeps = 1, defaults.elements, defaults.substeps
        for name, _, _ in PARAMETERS:
            setattr(self, name, getattr(defaults, name))
        self.model = None
        self.values = {name: 0.0 for name, _, _ in OUTPUTS}
        for name, unit, text in [
            ("a_g", "m/s2", "Absolute horizontal ground acceleration, +x to the right; held over a step"),
            ("F_fluid", "N", "Horizontal force of the liquid on the tank (the tank FMU's force_net_x); held"),
            ("M_fluid", "N.m", "Moment of the liquid on the tank about its base centre, counter-clockwise (moment_base)"),
        ]:
            self.register_variable(Real(name, causality=Fmi2Causality.input, description=f"{text} [{unit}]"))
        fixed = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        self.register_variable(Integer("kind", description="1: cantilever shaft, 2: guided (top rotation held)", **fixed))
        self.register_variable(Integer("elements", description="Beam-column elements along the shaft", **fixed))
        self.register_variable(Integer("substeps", description="Newmark steps per communication step", **fixed))
        for name, unit, text in PARAMETERS:
            self.register_variable(Real(name, description=f"{text} [{unit}]", **fixed))
        for name, unit, text in OUTPUTS:
            self.register_variable(
                Real(name, causality=Fmi2Causality.output, description=f"{text} [{unit}]",
                     getter=lambda name=name: self.values[name])
            )

    def exit_initialization_mode(self):
        from support_model import BLAS_VARIABLE, Support, parameters_from

        resources = Path(self.resources) if self.resources else None
        if resources is not None and (resources / "environment.json").is_file():
            # The builder's site-packages (openseespy, numpy), for a host whose Python is another.
            environment = json.loads((resources / "environment.json").read_text())
            for folder in environment.get("site_packages", []):
                if folder not in sys.path:
                    site.addsitedir(folder)
            if environment.get("blas") and not os.environ.get(BLAS_VARIABLE):
                os.environ[BLAS_VARIABLE] = environment["blas"]

        values = {name: float(getattr(self, name)) for name, _, _ in PARAMETERS}
        values.update(kind=KINDS.get(int(self.kind), str(self.kind)), elements=int(self.elements),
                      substeps=int(self.substeps))
        self.model = Support(parameters_from(values))
        self.refresh()

    def refresh(self):
        self.values = self.model.outputs()
        self.values["drift"] = self.values["u_top"] / self.model.p.height

    def do_step(self, current_time, step_size):
        try:
            self.model.step(step_size, self.a_g, self.F_fluid, self.M_fluid)
        except RuntimeError as e:
            self.log(str(e), Fmi2Status.discard)
            return False
        self.refresh()
        return True

    def _get_fmu_state(self):
        return {"model": self.model.save(), "inputs": [self.a_g, self.F_fluid, self.M_fluid]}

    def _set_fmu_state(self, state):
        self.model.restore(state["model"])
        self.a_g, self.F_fluid, self.M_fluid = state["inputs"]
        self.refresh()

    def terminate(self):
        if self.model is not None:
            self.model.close()

