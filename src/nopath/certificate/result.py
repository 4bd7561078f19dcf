"""The answer of a certification: :class:`Certificate` and its :class:`Component` values.

Verdicts:

* ``"infeasible"`` — a set of traced boundary components separates start from goal (paper
  Lemma 1): the start→goal segment crosses it an odd number of times, so no collision-free path
  exists *at this resolution*. ``culprits`` names the obstacles recorded on those components.
* ``"not_separated"`` — tracing finished and no traced component separates start and goal at
  this resolution. This is not a proof that a path exists.
* ``"unknown"`` — a budget ran out (``incomplete`` says which) or the query cannot be certified
  at this resolution (an endpoint within one lattice cell of an obstacle, a separating surface
  that winds round a continuous joint, ...).
* ``"feasible"`` — a witness planner found a path that passed a dense re-check with a
  guaranteed lower bound of the clearance and a Lipschitz bound: a proof that a path exists. It
  wins over a resolution-dependent separation; the notes then say the separation was an
  artefact of the resolution (a passage narrower than the lattice).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nopath.certificate.memory import PeakMemory
from nopath.certificate.reasons import check_reason
from nopath.notes import Note
from nopath.proof.prover import Proof
from nopath.triangulation.lattice import Lattice
from nopath.triangulation.trace import TraceResult

VERDICTS = ("infeasible", "feasible", "not_separated", "unknown")


@dataclass(frozen=True)
class Component:
    """One traced boundary component of C_obs."""

    id: int
    """Index of the component in the certificate."""
    crossings: int
    """How many times the start→goal segment crosses it (PL parity query)."""
    separating: bool
    """True iff it belongs to the set of components that separates start from goal (without
    continuous joints: iff ``crossings`` is odd)."""
    obstacles: list[str]
    """Names of the obstacles recorded at its crossing points, most frequent first."""
    edges: int
    """Crossing edges traced on this component."""
    reaches_boundary: bool = False
    """True if the component was cut by the (margin-grown) joint-limit box."""
    loop_crossings: list[int] = field(default_factory=list)
    """Crossings of the loop around each continuous coordinate (in ``Certificate.continuous``
    order); empty without continuous joints."""
    wraps: bool = False
    """True if it reaches a cut face of a continuous coordinate (it cannot certify)."""
    limits: list[str] = field(default_factory=list)
    """Joint-limit faces it reaches (``limit:<joint>:lower|upper``); they close it when it
    separates."""
    complete: bool = True
    """True if it was traced to its end. False when a budget cut the trace short or an early
    stop left it open: it is part of a surface, not a whole one, and separates nothing."""

    def to_dict(self) -> dict:
        return {
            "id": self.id,
            "crossings": self.crossings,
            "separating": self.separating,
            "obstacles": list(self.obstacles),
            "edges": self.edges,
            "reaches_boundary": self.reaches_boundary,
            "loop_crossings": list(self.loop_crossings),
            "wraps": self.wraps,
            "limits": list(self.limits),
            "complete": self.complete,
        }


@dataclass(frozen=True)
class Certificate:
    """The answer of :func:`nopath.certify` (verdicts: see the module docstring)."""

    verdict: str
    """``"infeasible"``, ``"feasible"``, ``"not_separated"`` or ``"unknown"``."""
    culprits: list[str]
    """Obstacle names on the separating component(s), most crossings first, then the joint-limit
    faces that close them (``limit:<joint>:lower|upper``); empty unless infeasible. This is the
    paper's notion (everything on the separating boundary), not a removal set: removing one
    culprit need not open a path (see :func:`nopath.explain`)."""
    components: list[Component]
    """Every traced component, in a deterministic order."""
    timings: dict[str, float]
    """Wall seconds per phase: ``seeding`` (segment, parity walks, rays), ``trace``,
    ``witness``, ``proof`` and ``total`` (peak memory per phase: :attr:`peak_rss`)."""
    resolution: float
    """Lattice resolution λ."""
    circumradius: float
    """Circumradius of a lattice simplex at this resolution (features thinner can be missed)."""
    lambda_max: float | None
    """Heuristic largest safe resolution ρ_min / (c σ_max) (None for plain functions)."""
    edges: int
    """Crossing edges traced."""
    fn_evals: int
    """Configurations evaluated by seeding and tracing (the witness search is not counted: it is
    time-bounded, so its count depends on the machine)."""
    incomplete: str | None
    """None, or why the answer is ``"unknown"``: a code of
    :data:`nopath.certificate.reasons.UNKNOWN_REASONS`, which says what it means."""
    seed: int
    """Random seed of the lattice offset and the ray directions (the ``seed`` argument)."""
    segment_crossings: int
    """Sign changes of ``fn`` found on the sampled start→goal segment."""
    parity_crossings: int
    """Crossings counted by the PL parity query along the segment."""
    parity: str
    """Parity mode used (``"pl"`` or ``"sampled"``)."""
    rays: int
    """Rays cast per inside midpoint."""
    trace_seeds: int
    """Seed points given to the tracer (parity seeds plus ray seeds)."""
    notes: list[Note] = field(default_factory=list)
    """Remarks on the answer, each with a stable code (:mod:`nopath.notes`)."""
    dim: int = 0
    """Dimension of the configuration space."""
    start: list[float] = field(default_factory=list)
    """Start configuration (continuous coordinates wrapped into the cut box)."""
    goal: list[float] = field(default_factory=list)
    """Goal configuration (continuous coordinates wrapped into the cut box)."""
    trace: TraceResult | None = field(default=None, repr=False, compare=False)
    """The raw tracing result (streamed edges when ``CertifyConfig.stream``); not serialised."""
    lattice: Lattice | None = field(default=None, repr=False, compare=False)
    """The lattice used (offset included); not serialised."""
    path: np.ndarray | None = field(default=None, repr=False, compare=False)
    """(K, d) witness path when the verdict is ``"feasible"``, else None; consecutive waypoints
    are joined by straight segments, the short way round continuous joints."""
    witness: dict | None = None
    """The witness search: planner, found, time, clearance bound, ... (None if none ran)."""
    traced_verdict: str | None = None
    """What the trace alone said (differs from ``verdict`` when a witness path overrides it)."""
    continuous: list[int] = field(default_factory=list)
    """Indices of the continuous (wrapping) coordinates."""
    model: dict | None = None
    """The collision model the answer is about (robot scenarios; None for plain functions)."""
    problem: str = "problem"
    """Name of the problem (the scenario's name)."""
    proof: Proof | None = field(default=None, compare=False)
    """The resolution-free proof search (``CertifyConfig(prove=True)``), or None when none ran:
    ``proof.proven`` says whether no path exists for the collision model itself."""
    refinement: list[dict] | None = None
    """``--resolution auto``: the levels run, coarse to fine (resolution, verdict, proven,
    edges, seconds); None for a single resolution."""
    lambda_max_sampled: float | None = None
    """λ_max from sampled Jacobian norms, as in the paper (reported beside the guaranteed
    :attr:`lambda_max`; a heuristic, not a bound)."""
    peak_rss: PeakMemory | None = field(default=None, compare=False)
    """The process's peak resident memory per phase of :attr:`timings` (how it was measured:
    :mod:`nopath.certificate.memory`); None when not measured."""

    def __post_init__(self) -> None:
        check_reason(self.incomplete)

    def _repr_html_(self) -> str:
        """A notebook shows the summary of ``nopath report``: the verdict, culprits, evidence."""
        from nopath.certificate.summary import summary_html

        return summary_html(self.to_dict())

    def to_dict(self) -> dict:
        """JSON-serialisable form (everything but ``trace`` and ``lattice``).

        What depends on the machine and the moment sits in ``timings``: the seconds per phase
        and, under ``timings["peak_rss"]``, the peak resident memory per phase
        (``{"method": ..., "bytes": {phase: bytes}}``, see :class:`PeakMemory`).
        """
        timings: dict = {k: float(v) for k, v in self.timings.items()}
        if self.peak_rss is not None:
            timings["peak_rss"] = self.peak_rss.to_dict()
        return {
            "problem": self.problem,
            "verdict": self.verdict,
            "culprits": list(self.culprits),
            "components": [c.to_dict() for c in self.components],
            "timings": timings,
            "resolution": float(self.resolution),
            "circumradius": float(self.circumradius),
            "lambda_max": None if self.lambda_max is None else float(self.lambda_max),
            "edges": int(self.edges),
            "fn_evals": int(self.fn_evals),
            "incomplete": self.incomplete,
            "seed": int(self.seed),
            "segment_crossings": int(self.segment_crossings),
            "parity_crossings": int(self.parity_crossings),
            "parity": self.parity,
            "rays": int(self.rays),
            "trace_seeds": int(self.trace_seeds),
            "notes": [n.to_dict() for n in self.notes],
            "dim": int(self.dim),
            "start": [float(x) for x in self.start],
            "goal": [float(x) for x in self.goal],
            "path": None if self.path is None else np.asarray(self.path).tolist(),
            "witness": None if self.witness is None else dict(self.witness),
            "traced_verdict": self.traced_verdict,
            "continuous": list(self.continuous),
            "model": None if self.model is None else dict(self.model),
            "proof": None if self.proof is None else self.proof.to_dict(),
            "lambda_max_sampled": self.lambda_max_sampled,
            "refinement": None if self.refinement is None else [dict(r) for r in self.refinement],
        }
