"""Builds the OpenSees support FMU with pythonfmu: python examples/opensees/build_fmu.py [--out fmu]

→ fmu/opensees_support.fmu. The FMU runs its model in the host's Python (pythonfmu); it carries the
builder's site-packages folders and the BLAS openseespy was found to need (resources/environment.json) so that a host whose Python is another
(slosh cosim loads $SLOSH_PYTHON's libpython) still finds openseespy. It is built for this machine.
"""

import argparse
import json
import site
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def build(out=ROOT / "fmu"):
    """Builds the FMU into the folder `out`; returns its path."""
    from pythonfmu.builder import FmuBuilder

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        environment = Path(work) / "environment.json"
        sys.path.insert(0, str(HERE))
        try:
            from support_model import find_blas

            environment.write_text(json.dumps(
                {"site_packages": site.getsitepackages() + [site.getusersitepackages()], "blas": find_blas()}
            ))
            return FmuBuilder.build_FMU(
                HERE / "support_fmu.py", dest=out / "opensees_support.fmu",
                project_files=[HERE / "support_model.py", environment],
                canGetAndSetFMUstate=True, canBeInstantiatedOnlyOncePerProcess=True,
            )
        finally:
            sys.path.remove(str(HERE))


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=str(ROOT / "fmu"))
    print(build(p.parse_args().out))
