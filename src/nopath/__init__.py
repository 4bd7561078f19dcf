"""nopath: certify that a robot arm cannot reach a goal, and name the obstacles that cause it.

The method traces the configuration-space obstacle boundary (zero set of a signed distance
function) with a Coxeter triangulation, decides separation by crossing parity and attributes
the separating boundary to named obstacles. See the README and ``docs/architecture.md``.

Public API::

    cert = nopath.certify("planar-2dof", resolution=0.05, rays=20, seed=0)
    cert = nopath.certify_function(fn, lower, upper, start, goal, resolution=0.1)
    certs = nopath.certify_many("4dof-link2", pairs)            # many (start, goal): one trace
    cert.verdict, cert.culprits, cert.components, cert.timings, cert.to_dict()
    problem = nopath.load_scenario("planar-2dof").problem()   # a validated nopath.Problem
    nopath.plan(problem, planner="rrtconnect", time=10.0)      # OMPL witness (nopath[plan])
    nopath.grid_connectivity(problem, resolution=0.05)         # dense-lattice flood fill
    nopath.svm_proof(problem, resolution=0.05, time=60.0)      # SVM baseline (nopath[svm])
    view = nopath.build_view(scenario, cert, explanation=exp)  # what the 3-D views draw
    nopath.write_report("report.html", view)                   # one offline HTML file
    nopath.LiveView(view, port=8080)                           # live 3-D view (nopath[view])

The rooms, low to high: ``geometry``, ``model``, ``triangulation``, ``cspace``, ``scenarios``,
``evidence``, ``certificate``, ``removal``/``batch``, ``bench``/``viz``, ``cli``
(``docs/architecture.md``).
"""

from nopath._version import __version__
from nopath.batch import CacheStats, TraceCache, certify_many
from nopath.certificate import Certificate, CertifyConfig, Component, certify, certify_function
from nopath.cspace import ObstacleUnion, Problem, SignedDistance
from nopath.errors import InputError
from nopath.evidence import (
    GridResult,
    PlanResult,
    SVMResult,
    grid_connectivity,
    plan,
    svm_proof,
)
from nopath.model import Obstacle, Robot, Scene
from nopath.notes import Note
from nopath.removal import (
    AdjustConfig,
    Adjustment,
    ExplainConfig,
    Explanation,
    RemovalClaim,
    adjust,
    explain,
)
from nopath.scenarios import Scenario, builtin_names, load_scenario
from nopath.triangulation import Lattice, LatticeBox, TraceConfig, TraceResult, trace_components
from nopath.viz import LiveView, ViewData, build_view, write_report

__all__ = [
    "AdjustConfig",
    "Adjustment",
    "CacheStats",
    "Certificate",
    "CertifyConfig",
    "Component",
    "ExplainConfig",
    "Explanation",
    "GridResult",
    "InputError",
    "Lattice",
    "LatticeBox",
    "LiveView",
    "Note",
    "Obstacle",
    "ObstacleUnion",
    "PlanResult",
    "Problem",
    "RemovalClaim",
    "Robot",
    "SVMResult",
    "Scenario",
    "Scene",
    "SignedDistance",
    "TraceCache",
    "TraceConfig",
    "TraceResult",
    "ViewData",
    "__version__",
    "adjust",
    "build_view",
    "builtin_names",
    "certify",
    "certify_function",
    "certify_many",
    "explain",
    "grid_connectivity",
    "load_scenario",
    "plan",
    "svm_proof",
    "trace_components",
    "write_report",
]
