"""Options of a certification: :class:`CertifyConfig` (every field documents its default)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from nopath._validate import as_points
from nopath.errors import InputError
from nopath.triangulation.trace import TraceProgress

PARITY_MODES = ("pl", "sampled")


@dataclass(frozen=True)
class CertifyConfig:
    """Options of :func:`certify_function` beyond the main keyword arguments."""

    line_samples: int = 1000
    """Minimum number of samples on the start→goal segment (paper: 1000). More are taken when
    needed so that consecutive samples are closer than half the resolution."""
    parity: str = "pl"
    """Parity query: ``"pl"`` counts sign changes of the piecewise-linear interpolant along the
    segment (every change is attributed to exactly one traced component: the verdict's query);
    ``"sampled"`` also reports the regula-falsi crossings of the sampled segment (the paper's
    query, for reproduction). A ``"sampled"`` separation that the PL query does not confirm
    is never reported as ``infeasible`` (it is ``unknown``)."""
    max_edges: int = 50_000_000
    """Tracing budget in crossing edges; when exceeded the verdict is ``"unknown"``."""
    max_seconds: float = math.inf
    """Tracing budget in seconds; when exceeded the verdict is ``"unknown"``."""
    max_memory_bytes: int | None = None
    """Tracing budget in bytes of the tracer's tables and frontier (None: the tracer's default,
    half of the physical memory); when it would be exceeded the verdict is ``"unknown"``
    (``max_memory``), never an out-of-memory error."""
    refine: bool = False
    """Refine traced crossing points by regula falsi on ``fn`` (costs evaluations)."""
    stream: bool = False
    """Keep every traced crossing edge and point in ``Certificate.trace`` (for plots/export)."""
    progress: Callable[[TraceProgress], None] | None = None
    """Called once per traced layer with the edges so far and the frontier size."""
    stage: Callable[[str], None] | None = None
    """Called with one line of text as a long stage starts (the witness search, the proof
    search) and during the proof search; ``nopath certify`` prints them on stderr."""
    early_stop: bool = True
    """Stop tracing as soon as every component the segment crosses has even parity: components
    only merge as tracing goes on, and a sum of even components is even, so the answer
    (``not_separated``) cannot change. The components are then reported partially traced."""
    settle: bool = True
    """With ``early_stop``, and without continuous joints: stop tracing as soon as a component
    the segment crosses an odd number of times is traced to its end. It separates on its own and
    no later edge can change it, so the verdict (``infeasible``) is the one a trace run to its
    end gives; the culprits are then that component's obstacles, a subset of the full trace's
    (which adds those of every other odd component), and the components still open are reported
    partial (``Component.complete``). False: trace every crossed component to its end."""
    focus: bool = True
    """With ``early_stop``: while the segment's crossings lie in two or more odd-parity sets,
    trace best-first toward joining them (``TraceConfig.focus``) instead of breadth-first. It
    changes only the order in which edges are traced, so a trace that runs to its end gives the
    same verdict and culprits; a feasible-looking problem is settled (``not_separated``) after
    far fewer edges when its crossings are far apart on one boundary component. False: plain
    breadth-first tracing."""
    witness_time: float = 3.0
    """Seconds of witness-path search (OMPL); 0 disables it. A short slice (``witness_first``)
    runs before tracing (feasible problems are often solved in milliseconds), the rest only after
    an ``infeasible`` trace. Needs a Lipschitz bound (given by ``nopath.certify``) and OMPL."""
    witness_unresolved: float = 15.0
    """Seconds of the certificate-guided witness search after a trace that separates nothing
    (``not_separated``, ``unknown``): PRM with samples pushed into the narrow passages around
    the traced boundary. There the user wants a path, and a narrow one is the likely reason
    none was found before tracing (``scara-small``: a passage of under a millimetre, found in
    0.6-6.3 s for seeds 0-4). PRM grows its roadmap in a second thread, so which path is found
    (and, near the budget, whether one is) can vary between runs; a found path is always
    re-checked. 0 disables it."""
    witness_hints: object = None
    """(K, d) configurations that the guided search (``witness_unresolved``) also samples
    around, beside the traced boundary, or None: a path known in a nearby problem
    (``nopath.adjust`` passes the verified paths of larger changes, which pass near where the
    narrower passage opens). They steer the sampling only; a path found is checked as any."""
    prove: bool = False
    """After an ``infeasible`` trace, search for a resolution-free proof (``docs/proofs.md``):
    ``Certificate.proof.proven`` then says that no path exists for the collision model itself,
    at any resolution. Robots with bounded joints (or functions with a Lipschitz bound)."""
    proof_time: float = 60.0
    """Seconds the proof search may take; past it ``proof.proven`` is False ("budget")."""
    proof_resolution: float | None = None
    """Lattice resolution of the proof surface (None: the certificate's)."""
    witness_planner: str = "rrtconnect"
    """Planner of the witness search (see ``nopath.evidence.witness.PLANNERS``)."""
    witness_first: float = 0.5
    """Seconds of ``witness_time`` spent before tracing (at most all of it); the rest runs after
    an ``infeasible`` trace. 0 traces first and searches only after an ``infeasible`` trace.
    Raise it where most problems are feasible (a path found first skips the trace)."""
    domain_margin: bool = True
    """Trace in the joint-limit box grown by one simplex diameter in every bounded coordinate,
    evaluating fn at the nearest point of the box: crossings next to a joint limit are then
    always attributed, and the grown box has exactly the free-space connectivity of the
    joint-limit box. False traces in the box itself (crossings in simplices that cross a limit
    then make the answer ``unknown``). Continuous coordinates are never grown."""

    def __post_init__(self) -> None:
        if int(self.line_samples) < 2:
            raise InputError(f"line_samples must be >= 2, got {self.line_samples}")
        if self.parity not in PARITY_MODES:
            raise InputError(f"parity must be one of {PARITY_MODES}, got {self.parity!r}")
        if int(self.max_edges) < 1:
            raise InputError(f"max_edges must be >= 1, got {self.max_edges}")
        if not self.max_seconds > 0:
            raise InputError(f"max_seconds must be > 0, got {self.max_seconds}")
        if self.max_memory_bytes is not None and not int(self.max_memory_bytes) > 0:
            raise InputError(f"max_memory_bytes must be > 0, got {self.max_memory_bytes}")
        if not (math.isfinite(self.witness_time) and self.witness_time >= 0):
            raise InputError(
                f"witness_time must be a number of seconds >= 0, got {self.witness_time}"
            )
        if self.witness_hints is not None:
            object.__setattr__(
                self, "witness_hints", as_points("witness_hints", self.witness_hints)
            )
        if not (math.isfinite(self.proof_time) and self.proof_time > 0):
            raise InputError(f"proof_time must be seconds > 0, got {self.proof_time}")
        if self.proof_resolution is not None and not (
            math.isfinite(self.proof_resolution) and self.proof_resolution > 0
        ):
            raise InputError(f"proof_resolution must be > 0, got {self.proof_resolution}")
        if not (math.isfinite(self.witness_unresolved) and self.witness_unresolved >= 0):
            raise InputError(
                f"witness_unresolved must be seconds >= 0, got {self.witness_unresolved}"
            )
        if not (math.isfinite(self.witness_first) and self.witness_first >= 0):
            raise InputError(f"witness_first must be seconds >= 0, got {self.witness_first}")
