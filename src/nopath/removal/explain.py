"""Which obstacles to remove: inclusion-minimal removal sets, each claim with its evidence.

For an ``infeasible`` certificate, :func:`explain` searches the obstacle sets whose removal
connects start and goal (the minimum constraint removal problem, Hauser, IJRR 2014; NP-hard in
general). It searches exactly up to a size ``max_size``, smallest sets first, within a time
budget, and prunes every superset of a set already found sufficient: removing more obstacles
only adds free space, so a superset of a sufficient set is sufficient and not minimal.
Candidates are ordered by the certificate's evidence (culprits by crossing weight first), but
every obstacle of the problem is tried: a removal can also open the goal through an obstacle
that no traced component recorded.

Joint-limit culprits (``limit:<joint>:lower|upper``, the faces of the joint-limit box that close
a separating component) are candidates too, tried after the obstacle culprits: "removing" one
widens that limit, to the robot description's own limit where the scenario narrowed it, else by
a quarter of the joint's range (:meth:`nopath.cspace.Problem.widened`).

Each claim carries its evidence, with honest labels:

* ``sufficient`` — a path exists in the problem without the set: found by the witness planner
  and verified by the same dense re-check as a ``feasible`` verdict (the path is kept);
* ``not_sufficient`` — still separated after the removal, re-certified ``infeasible`` at the
  same resolution (with its remaining culprits): resolution-dependent, like the verdict;
* ``undecided`` — the budget ran out, or neither a path nor a separation was found.

Per set, cheapest evidence first (the order only saves time; every outcome rests on its own
evidence):

1. a set that leaves the certificate's separating components untouched (no vertex of their
   crossing edges takes its distance from a removed obstacle, no widened face reached) is
   ``not_sufficient`` at once: a new trace would find the same components
   (:mod:`nopath.removal.reuse`);
2. a short witness search, when the set removes a culprit (an opened passage usually gives a
   path in milliseconds);
3. a new certification at the same resolution;
4. when that separates nothing: the plain planner, then the guided witness search (PRM
   sampling around where the removed obstacles' boundary was traced, pushed to the middle of
   the passage).
"""

from __future__ import annotations

import itertools
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from nopath.certificate import Certificate, CertifyConfig, certify_problem
from nopath.certificate.witness_search import guided_plan
from nopath.cspace.limits import parse_limit
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.evidence.witness import plan_attempts
from nopath.notes import Note
from nopath.removal.reuse import Separation, capture
from nopath.scenarios import Scenario, as_problem

STATUSES = ("sufficient", "not_sufficient", "undecided")


@dataclass(frozen=True)
class ExplainConfig:
    """Options of :func:`explain` (every field documents its default)."""

    witness_first: float = 0.2
    """Seconds of witness search per removal set before any tracing, when the set removes a
    culprit (otherwise the re-certification runs first: the separation most likely stays)."""
    witness_after: float = 2.0
    """Seconds of the plain planner for a set whose re-trace is no longer separated (it
    decides the easy ones, deterministically when it succeeds)."""
    witness_guided: float = 20.0
    """Seconds of the guided witness search (PRM around the removed obstacles' traced
    boundary) for such a set when the plain planner found nothing (PRM grows its roadmap in
    a thread of its own: what it finds can differ from run to run)."""
    hints: int = 5000
    """Most boundary points given to the guided search."""
    planner: str = "rrtconnect"
    """Witness planner (``nopath.evidence.PLANNERS``)."""
    max_edges: int = 50_000_000
    """Edge budget of each re-certification (a budget that runs out leaves the set undecided)."""

    def __post_init__(self) -> None:
        for name in ("witness_first", "witness_guided", "witness_after"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise InputError(f"{name} must be a number of seconds >= 0, got {v!r}")
        if isinstance(self.hints, bool) or not isinstance(self.hints, int) or self.hints < 0:
            raise InputError(f"hints must be an integer >= 0, got {self.hints!r}")


@dataclass(frozen=True)
class RemovalClaim:
    """What removing one set of obstacles does, with the evidence."""

    removed: tuple[str, ...]
    """The obstacles removed (problem order)."""
    status: str
    """``"sufficient"``, ``"not_sufficient"`` or ``"undecided"`` (module docstring)."""
    evidence: dict
    """sufficient: planner, clearance bound, configurations checked; not_sufficient: the
    re-certified verdict, remaining culprits, resolution, edges; undecided: the reason."""
    seconds: float
    """Wall seconds spent deciding it."""
    path: np.ndarray | None = field(default=None, repr=False, compare=False)
    """(K, d) verified path of a sufficient set (waypoints joined as in ``Certificate.path``)."""

    def to_dict(self) -> dict:
        return {
            "removed": list(self.removed),
            "status": self.status,
            "evidence": dict(self.evidence),
            "seconds": float(self.seconds),
            "path": None if self.path is None else np.asarray(self.path).tolist(),
        }


@dataclass(frozen=True)
class Explanation:
    """The answer of :func:`explain`."""

    problem: str
    """Name of the problem."""
    verdict: str
    """The certificate's verdict (removal sets are searched only when it is ``infeasible``)."""
    culprits: list[str]
    """The certificate's culprits (obstacles on the separating boundary, not a removal set)."""
    sufficient: list[RemovalClaim]
    """Inclusion-minimal sufficient sets found, smallest first (each with a verified path)."""
    insufficient: list[RemovalClaim]
    """Sets re-certified as still separated (at the certificate's resolution)."""
    undecided: list[RemovalClaim]
    """Sets neither proven sufficient nor re-certified separated."""
    max_size: int
    """Largest set size searched."""
    complete: bool
    """True when every set up to ``max_size`` was decided or pruned (no budget ran out)."""
    candidates: list[str]
    """The obstacles considered, in the order they were tried."""
    resolution: float
    """Resolution of the certificate and of every re-certification."""
    timings: dict[str, float]
    """Wall seconds: ``certify`` (0 when a certificate was given), ``search``, ``total``."""
    notes: list[Note] = field(default_factory=list)
    """Remarks (why nothing was searched, budget, self-collision culprits, ...)."""
    certificate: Certificate | None = field(default=None, repr=False, compare=False)
    """The certificate explained."""

    @property
    def claims(self) -> list[RemovalClaim]:
        """Every claim, in the order it was decided."""
        return sorted(
            self.sufficient + self.insufficient + self.undecided,
            key=lambda c: (len(c.removed), c.removed),
        )

    def to_dict(self) -> dict:
        return {
            "problem": self.problem,
            "verdict": self.verdict,
            "culprits": list(self.culprits),
            "sufficient": [c.to_dict() for c in self.sufficient],
            "insufficient": [c.to_dict() for c in self.insufficient],
            "undecided": [c.to_dict() for c in self.undecided],
            "max_size": self.max_size,
            "complete": self.complete,
            "candidates": list(self.candidates),
            "resolution": float(self.resolution),
            "timings": {k: float(v) for k, v in self.timings.items()},
            "notes": [n.to_dict() for n in self.notes],
        }


def explain(
    problem: Problem | Scenario | str | Path,
    certificate: Certificate | None = None,
    max_size: int = 2,
    time: float = 60.0,
    seed: int = 0,
    config: ExplainConfig | None = None,
    *,
    resolution: float | None = None,
    progress: Callable[[str], None] | None = None,
) -> Explanation:
    """The smallest obstacle sets whose removal restores a path (module docstring).

    ``problem`` is a removable :class:`~nopath.cspace.Problem` (robot scenarios, or an
    :class:`~nopath.cspace.ObstacleUnion`), a scenario, a built-in name or a scenario file.
    ``certificate``: the problem's certificate, computed here (witness off) when None.
    ``max_size``: the largest set size searched; ``time``: seconds for the search;
    ``seed``: the lattice offset and the witness planner's seed (fixed: the same inputs give the
    same explanation, up to a witness search cut by its time limit and the path, not the
    status, of a set the guided PRM opened). ``progress``: called with
    one line of text as the certificate is computed and as each set is tried.
    """
    t0 = _time.perf_counter()
    cfg = config or ExplainConfig()
    prob = as_problem(problem)
    _check_args(prob, max_size, time, seed)
    t_cert = 0.0
    separation = None
    if certificate is None:
        if progress is not None:
            progress("explain: certifying the problem first")
        tc = _time.perf_counter()
        certificate, separation = capture(prob, resolution, seed, CertifyConfig(witness_time=0))
        t_cert = _time.perf_counter() - tc
    search = _Search(prob, certificate, max_size, time, seed, cfg)
    search.separation = separation
    search.progress = progress
    notes = search.run()
    return Explanation(
        problem=prob.name,
        verdict=certificate.verdict,
        culprits=list(certificate.culprits),
        sufficient=search.by_status("sufficient"),
        insufficient=search.by_status("not_sufficient"),
        undecided=search.by_status("undecided"),
        max_size=int(max_size),
        complete=search.complete,
        candidates=search.candidates,
        resolution=float(certificate.resolution),
        timings={"certify": t_cert, "search": search.seconds, "total": _time.perf_counter() - t0},
        notes=notes,
        certificate=certificate,
    )


def _check_args(prob: Problem, max_size, time_budget, seed) -> None:
    if not prob.removable:
        raise InputError(
            f"{prob.name}: its obstacles cannot be removed (build the problem from a scenario "
            "or from a nopath.ObstacleUnion)"
        )
    if isinstance(max_size, bool) or not isinstance(max_size, int) or max_size < 1:
        raise InputError(f"max_size must be an integer >= 1, got {max_size!r}")
    if not (isinstance(time_budget, int | float) and time_budget > 0):
        raise InputError(f"time must be a number of seconds > 0, got {time_budget!r}")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InputError(f"seed must be an integer >= 0, got {seed!r}")


class _Search:
    """The removal-set search of one certificate (smallest sets first, supersets pruned)."""

    def __init__(self, prob, cert, max_size, budget, seed, cfg):
        self.prob, self.cert, self.max_size = prob, cert, max_size
        self.budget, self.seed, self.cfg = float(budget), seed, cfg
        self.claims: list[RemovalClaim] = []
        self.complete = True
        self.seconds = 0.0
        self.candidates = _candidates(prob, cert)
        self.progress: Callable[[str], None] | None = None
        self.separation: Separation | None = None

    def by_status(self, status: str) -> list[RemovalClaim]:
        return [c for c in self.claims if c.status == status]

    def run(self) -> list[Note]:
        notes: list[Note] = []
        if self.cert.verdict != "infeasible":
            notes.append(Note("nothing_to_remove", _nothing_message(self.cert)))
            return notes
        self_culprits = [c for c in self.cert.culprits if c.startswith("self:")]
        if self_culprits:
            notes.append(
                Note(
                    "self_collision_culprit",
                    f"self-collision culprit(s) {', '.join(self_culprits)} cannot be removed: "
                    "removal sets consider the scene's obstacles",
                )
            )
        t0 = _time.perf_counter()
        found: list[frozenset[str]] = []
        n_sets = sum(math.comb(len(self.candidates), k) for k in range(1, self.max_size + 1))
        tried = 0
        for size in range(1, self.max_size + 1):
            for combo in itertools.combinations(self.candidates, size):
                tried += 1
                if any(f <= set(combo) for f in found):
                    continue  # a superset of a sufficient set: sufficient, not minimal
                if self.progress is not None:
                    spent = _time.perf_counter() - t0
                    self.progress(
                        f"explain: set {tried} of at most {n_sets} ({', '.join(combo)}), "
                        f"{spent:.0f} of {self.budget:g} s"
                    )
                left = self.budget - (_time.perf_counter() - t0)
                if left <= 0:
                    self.complete = False
                    notes.append(
                        Note(
                            "removal_budget",
                            f"the removal-set budget of {self.budget:g} s ran out before every "
                            f"set of up to {self.max_size} obstacle(s) was decided",
                        )
                    )
                    self.seconds = _time.perf_counter() - t0
                    return notes
                claim = self.decide(tuple(combo), left)
                self.claims.append(claim)
                if claim.status == "sufficient":
                    found.append(frozenset(combo))
                elif claim.status == "undecided":
                    self.complete = False
        self.seconds = _time.perf_counter() - t0
        return notes

    def decide(self, removed: tuple[str, ...], left: float) -> RemovalClaim:
        """:meth:`_decide`, with the new bound of each widened joint limit in the evidence."""
        claim = self._decide(removed, left)
        limits = [n for n in removed if parse_limit(n) is not None]
        if limits:
            wide = self.prob.widened(limits)
            names = list(self.prob.joint_names)
            bounds = {}
            for n in limits:
                joint, side = parse_limit(n)
                i = names.index(joint)
                bounds[n] = float(wide.lower[i] if side == "lower" else wide.upper[i])
            claim.evidence["widened_to"] = bounds
        return claim

    def _decide(self, removed: tuple[str, ...], left: float) -> RemovalClaim:
        """The first trace's separation when the set leaves it untouched; else a short witness
        (when a culprit goes); else re-certify at the same resolution; else the planner and the
        guided witness. Every outcome rests on its own evidence; the order only saves time."""
        t0 = _time.perf_counter()
        kept = None if self.separation is None else self.separation.untouched(removed)
        if kept is not None:
            evidence = {
                "verdict": "infeasible",
                "culprits": _group_culprits(self.cert, kept.components, removed),
                "resolution": float(self.cert.resolution),
                "edges": int(kept.edges),
                "resolution_dependent": True,
                "reused": (
                    f"no vertex of the separating surface ({kept.edges} crossing edges, "
                    f"{kept.vertices} vertices) takes its distance from the removed "
                    "obstacles, and it reaches no widened limit: a new trace finds it again"
                ),
            }
            return RemovalClaim(removed, "not_sufficient", evidence, _time.perf_counter() - t0)
        reduced = _reduced(self.prob, removed)
        opens_boundary = any(n in self.cert.culprits for n in removed)
        if self.prob.lipschitz is not None and opens_boundary:
            res = self._witness(reduced, min(self.cfg.witness_first, left))
            if res is not None and res.found:
                return _sufficient(removed, res, t0)
        cert = certify_problem(
            reduced,
            self.cert.resolution,
            self.cert.rays,
            self.seed,
            CertifyConfig(
                witness_time=0,
                max_seconds=max(left - (_time.perf_counter() - t0), 1e-3),
                max_edges=self.cfg.max_edges,
            ),
        )
        if cert.verdict == "infeasible":
            evidence = {
                "verdict": "infeasible",
                "culprits": list(cert.culprits),
                "resolution": float(cert.resolution),
                "edges": int(cert.edges),
                "resolution_dependent": True,
            }
            return RemovalClaim(removed, "not_sufficient", evidence, _time.perf_counter() - t0)
        if cert.verdict == "not_separated" and self.prob.lipschitz is not None:
            budget = min(
                self.cfg.witness_after + (0.0 if opens_boundary else self.cfg.witness_first),
                left - (_time.perf_counter() - t0),
            )
            res = self._witness(reduced, budget)
            if res is None or not res.found:
                res = self._guided(reduced, removed, left - (_time.perf_counter() - t0))
            if res is not None and res.found:
                return _sufficient(removed, res, t0)
        why = (
            f"re-certified {cert.verdict}"
            + (f" ({cert.incomplete})" if cert.incomplete else "")
            + ", and the witness planner found no path"
        )
        return RemovalClaim(
            removed,
            "undecided",
            {"reason": why, "verdict": cert.verdict},
            _time.perf_counter() - t0,
        )

    def _guided(self, reduced: Problem, removed: tuple[str, ...], left: float):
        """PRM sampling around the removed obstacles' traced boundary and the endpoints."""
        seconds = min(self.cfg.witness_guided, left)
        if seconds <= 1e-3:
            return None
        hints = np.zeros((0, reduced.dim))
        if self.separation is not None:
            hints = self.separation.hints(removed, self.cfg.hints, self.seed)
        try:
            return guided_plan(reduced, hints, seconds, self.seed)
        except InputError:  # OMPL missing: the trace decides alone
            return None

    def _witness(self, reduced: Problem, seconds: float):
        if seconds <= 1e-3:
            return None
        try:
            res, _ = plan_attempts(reduced, self.cfg.planner, seconds, self.seed)
            return res
        except InputError:  # OMPL missing: the trace decides alone
            return None


def _sufficient(removed, res, t0) -> RemovalClaim:
    evidence = {
        "planner": res.planner,
        "min_clearance_bound": float(res.min_clearance_bound),
        "checked": int(res.checked),
        "waypoints": len(res.path),
        "verified": True,
    }
    return RemovalClaim(removed, "sufficient", evidence, _time.perf_counter() - t0, path=res.path)


def _group_culprits(cert: Certificate, ids, removed) -> list[str]:
    """The certificate's culprits that lie on components ``ids`` (its order), less ``removed``."""
    on = set()
    for c in cert.components:
        if c.id in ids:
            on.update(c.obstacles)
            on.update(c.limits)
    return [c for c in cert.culprits if c in on and c not in removed]


def _candidates(prob: Problem, cert: Certificate) -> list[str]:
    """What to try: the obstacle culprits by crossing weight, then the joint-limit culprits
    (widened, not removed), then every other obstacle (names)."""
    names = [n for n in prob.names if not n.startswith("self:")]
    culprits = [c for c in cert.culprits if c in names]
    limits = [c for c in cert.culprits if parse_limit(c) is not None]
    return culprits + limits + sorted(n for n in names if n not in culprits)


def _reduced(prob: Problem, removed: tuple[str, ...]) -> Problem:
    """The problem without the removed obstacles, its removed joint-limit faces widened
    (:meth:`~nopath.cspace.Problem.widened`)."""
    limits = [n for n in removed if parse_limit(n) is not None]
    obstacles = [n for n in removed if parse_limit(n) is None]
    out = prob.without(obstacles) if obstacles else prob
    return out.widened(limits) if limits else out


def _nothing_message(cert: Certificate) -> str:
    if cert.verdict == "feasible":
        return "a path exists already: nothing needs to be removed"
    return f"the certificate is {cert.verdict}, not infeasible: there is no separation to explain"
