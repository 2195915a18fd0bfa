"""SSP import against an independent SSP writer and reader, pyssp-standard.

The coupled system of examples/coupled_system.toml (record → support FMU ↔ tank FMU, Jacobi) is
written as an SSP 1.0 package by pyssp-standard: both FMUs under resources/, the support's
parameters inline, the tank's in a parameter set file (its `method` an ssv:Enumeration), the ground
acceleration a system input and the recorded variables system outputs named as the TOML file's
columns. pyssp-standard reads the package back and validates its description against the SSP 1.0
schema; `slosh cosim system.ssp` (stop time from the DefaultExperiment, step from the FMUs) writes
the same bytes as `slosh cosim system.toml`.
"""

from pathlib import Path

from pyssp_standard.common_content_ssc import TypeReal
from pyssp_standard.parameter_types import ParameterType
from pyssp_standard.ssd import Component, Connection, Connector, DefaultExperiment, ParameterBinding, System
from pyssp_standard.ssp import SSP
from pyssp_standard.ssv import SSV, SSVElem
from test_cosim import coupled_system, master

ROOT = Path(__file__).resolve().parents[2]
RECORDED = ["support.u", "support.a_tank", "support.base_shear", "tank.force_net_x", "tank.eta_left", "tank.eta_right"]


def real(value, unit):
    # pyssp-standard writes every attribute it is given: a Real needs its unit.
    return {"name": None, "type_name": "Real", "type_value": ParameterType("Real", {"value": repr(value), "unit": unit})}


def write_coupled_ssp(path, tank_fmu, support_fmu, stop):
    with SSP(path, mode="w") as ssp:
        ssp.add_resource(Path(support_fmu))
        ssp.add_resource(Path(tank_fmu))
        with SSV(ssp.ssp_resource_path / "tank.ssv", mode="w") as ssv:
            ssv.add_parameter("method", "Enumeration", value="linear", name="Method")
            ssv.add_parameter("linear.modes", "Integer", value=3)
            ssv.add_parameter("linear.damping_ratio", "Real", value=0.005, unit="1")
        with ssp.system_structure as ssd:
            ssd.name, ssd.version = "coupled", "1.0"
            system = System(name="coupled")
            system.connectors.append(Connector(name="a_g", kind="input", type_=TypeReal("m/s2")))
            support = Component()
            support.name, support.source = "support", f"resources/{Path(support_fmu).name}"
            support.component_type = "application/x-fmu-sharedlibrary"
            for name, kind, unit in [("a_g", "input", "m/s2"), ("F_fluid", "input", "N"), ("a_tank", "output", "m/s2"),
                                     ("u", "output", "m"), ("base_shear", "output", "N")]:
                support.connectors.append(Connector(name=name, kind=kind, type_=TypeReal(unit)))
            values = [("mass", 5000.0, "kg"), ("stiffness", 1233700.550136170, "N/m"), ("damping_ratio", 0.02, "1")]
            parameters = [dict(real(v, u), name=n) for n, v, u in values]
            support.parameter_bindings = [ParameterBinding(ssv=SSVElem(name="support", parameters=parameters))]
            tank = Component()
            tank.name, tank.source = "tank", f"resources/{Path(tank_fmu).name}"
            for name, kind, unit in [("a_x", "input", "m/s2"), ("force_net_x", "output", "N"), ("eta_left", "output", "m"),
                                     ("eta_right", "output", "m")]:
                tank.connectors.append(Connector(name=name, kind=kind, type_=TypeReal(unit)))
            tank.parameter_bindings = [ParameterBinding(source="resources/tank.ssv")]
            system.elements += [support, tank]
            links = [(None, "a_g", "support", "a_g"), ("support", "a_tank", "tank", "a_x"),
                     ("tank", "force_net_x", "support", "F_fluid")]
            for recorded in RECORDED:
                element, variable = recorded.split(".")
                system.connectors.append(Connector(name=recorded, kind="output", type_=TypeReal(None)))
                links.append((element, variable, None, recorded))
            for start, start_connector, end, end_connector in links:
                system.connections.append(Connection(start_element=start, start_connector=start_connector,
                                                     end_element=end, end_connector=end_connector))
            ssd.system = system
            experiment = DefaultExperiment()
            experiment.start_time, experiment.stop_time = 0.0, stop
            ssd.default_experiment = experiment
    return path


def test_an_ssp_written_by_pyssp_standard_gives_the_toml_systems_results(tmp_path, fmu_path, support_fmu):
    package = write_coupled_ssp(tmp_path / "coupled.ssp", fmu_path, support_fmu, 8.0)
    with SSP(package, mode="r") as ssp:
        with ssp.system_structure as ssd:
            ssd.__check_compliance__()  # the SSP 1.0 schema (xmlschema raises if it fails)
            assert ssd.check_connections() == []
            assert len(ssd.system.elements) == 2 and len(ssd.system.connections) == 3 + len(RECORDED)
    master(str(package), "--record", f"a_g={ROOT}/records/KOBE_SHI000.csv", "--out", str(tmp_path / "ssp.csv"))
    master(str(coupled_system(tmp_path, fmu_path, support_fmu, 8.0)))
    toml, ssp = (tmp_path / "rust.csv").read_text(), (tmp_path / "ssp.csv").read_text()
    assert toml.splitlines()[0] == ",".join(f'"{c}"' for c in ["time", *RECORDED])
    assert len(toml.splitlines()) == 802
    assert ssp == toml
