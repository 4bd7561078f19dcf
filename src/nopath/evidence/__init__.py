"""Evidence beside a certificate: a verified witness path (OMPL), the dense-lattice flood fill
and the SVM-manifold baseline. Each takes a :class:`~nopath.cspace.Problem` (or a scenario)."""

from nopath.evidence.grid import GridResult, grid_connectivity
from nopath.evidence.paths import PathCheck, check_path, check_segments
from nopath.evidence.svm import SVMConfig, SVMResult, svm_proof, svm_proof_problem
from nopath.evidence.witness import (
    PLANNERS,
    PlanConfig,
    PlanResult,
    plan,
    plan_attempts,
    plan_function,
    plan_problem,
    planner_names,
)

__all__ = [
    "PLANNERS",
    "GridResult",
    "PathCheck",
    "PlanConfig",
    "PlanResult",
    "SVMConfig",
    "SVMResult",
    "check_path",
    "check_segments",
    "grid_connectivity",
    "plan",
    "plan_attempts",
    "plan_function",
    "plan_problem",
    "planner_names",
    "svm_proof",
    "svm_proof_problem",
]
