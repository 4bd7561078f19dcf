"""nopath: certify that a robot arm cannot reach a goal, and name the obstacles that cause it.

The method traces the configuration-space obstacle boundary (zero set of a signed distance
function) with a Coxeter triangulation, decides separation by crossing parity and attributes
the separating boundary to named obstacles. See the README and ``docs/``.

Public API::

    cert = nopath.certify("planar-2dof", resolution=0.05, rays=20, seed=0)
    cert = nopath.certify_function(fn, lower, upper, start, goal, resolution=0.1)
    cert.verdict, cert.culprits, cert.components, cert.timings, cert.to_dict()
"""

__version__ = "0.1.0"

from nopath.certificate import Certificate, CertifyConfig, Component, certify_function
from nopath.cspace import SignedDistance
from nopath.errors import InputError
from nopath.lattice import Lattice, LatticeBox
from nopath.robot import Robot
from nopath.scenario import Scenario, builtin_names, certify, load_scenario
from nopath.scene import Obstacle, Scene
from nopath.trace import TraceConfig, TraceResult, trace_components

__all__ = [
    "Certificate",
    "CertifyConfig",
    "Component",
    "InputError",
    "Lattice",
    "LatticeBox",
    "Obstacle",
    "Robot",
    "Scenario",
    "Scene",
    "SignedDistance",
    "TraceConfig",
    "TraceResult",
    "__version__",
    "builtin_names",
    "certify",
    "certify_function",
    "load_scenario",
    "trace_components",
]
