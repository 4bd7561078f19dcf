"""nopath: certify that a robot arm cannot reach a goal, and name the obstacles that cause it.

The method traces the configuration-space obstacle boundary (zero set of a signed distance
function) with a Coxeter triangulation, decides separation by crossing parity and attributes
the separating boundary to named obstacles. See the README and ``docs/``.

Public API::

    cert = nopath.certify("planar-2dof", resolution=0.05, rays=20, seed=0)
    cert = nopath.certify_function(fn, lower, upper, start, goal, resolution=0.1)
    cert.verdict, cert.culprits, cert.components, cert.timings, cert.to_dict()
    nopath.plan("planar-2dof", planner="rrtconnect", time=10.0)   # OMPL witness (nopath[plan])
    nopath.grid_connectivity("planar-2dof", resolution=0.05)      # dense-lattice flood fill
    nopath.svm_proof("planar-2dof", resolution=0.05, time=60.0)   # SVM baseline (nopath[svm])

``nopath.plan`` is the planning function; its module is ``nopath.plan`` in ``sys.modules``
(``from nopath.plan import check_path`` works as usual).
"""

__version__ = "0.1.0"

from nopath.certificate import Certificate, CertifyConfig, Component, certify_function
from nopath.cspace import SignedDistance
from nopath.errors import InputError
from nopath.grid import GridResult, grid_connectivity
from nopath.lattice import Lattice, LatticeBox
from nopath.plan import PlanResult

# The API names the planning function nopath.plan: it shadows the submodule attribute
# (the module stays importable as nopath.plan through sys.modules).
from nopath.plan import plan as plan
from nopath.robot import Robot
from nopath.scenario import Scenario, builtin_names, certify, load_scenario
from nopath.scene import Obstacle, Scene
from nopath.svm import SVMResult, svm_proof
from nopath.trace import TraceConfig, TraceResult, trace_components

__all__ = [
    "Certificate",
    "CertifyConfig",
    "Component",
    "GridResult",
    "InputError",
    "Lattice",
    "LatticeBox",
    "Obstacle",
    "PlanResult",
    "Robot",
    "SVMResult",
    "Scenario",
    "Scene",
    "SignedDistance",
    "TraceConfig",
    "TraceResult",
    "__version__",
    "builtin_names",
    "certify",
    "certify_function",
    "grid_connectivity",
    "load_scenario",
    "plan",
    "svm_proof",
    "trace_components",
]
