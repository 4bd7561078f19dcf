"""nopath: certify that a robot arm cannot reach a goal, and name the obstacles that cause it.

The method traces the configuration-space obstacle boundary (zero set of a signed distance
function) with a Coxeter triangulation, decides separation by crossing parity and attributes
the separating boundary to named obstacles. See the README and ``docs/``.

Public API::

    cert = nopath.certify("planar-2dof", resolution=0.05, rays=20, seed=0)
    cert = nopath.certify_function(fn, lower, upper, start, goal, resolution=0.1)
    cert.verdict, cert.culprits, cert.components, cert.timings, cert.to_dict()
    nopath.evidence.witness("planar-2dof", planner="rrtconnect", time=10.0)   # OMPL witness (nopath[plan])
    nopath.grid_connectivity("planar-2dof", resolution=0.05)      # dense-lattice flood fill
    nopath.svm_proof("planar-2dof", resolution=0.05, time=60.0)   # SVM baseline (nopath[svm])

``nopath.evidence.witness`` is the planning function; its module is ``nopath.evidence.witness`` in ``sys.modules``
(``from nopath.evidence.witness import check_path`` works as usual).
"""

__version__ = "0.1.0"

from nopath.certify.pipeline import Certificate, CertifyConfig, Component, certify_function
from nopath.cspace.signed_distance import SignedDistance
from nopath.errors import InputError
from nopath.evidence.grid import GridResult, grid_connectivity
from nopath.triangulation.lattice import Lattice, LatticeBox
from nopath.evidence.witness import PlanResult

# The API names the planning function nopath.evidence.witness: it shadows the submodule attribute
# (the module stays importable as nopath.evidence.witness through sys.modules).
from nopath.evidence.witness import plan as plan
from nopath.model.robot import Robot
from nopath.scenarios import Scenario, builtin_names, certify, load_scenario
from nopath.model.scene import Obstacle, Scene
from nopath.evidence.svm import SVMResult, svm_proof
from nopath.triangulation.trace import TraceConfig, TraceResult, trace_components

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
