"""The witness-path search inside a certification, in time slices (OMPL, the ``plan`` extra).

A short slice runs before tracing (feasible problems are often solved in milliseconds); the
rest of ``witness_time`` after an ``infeasible`` trace (a passage narrower than the resolution);
after a trace that separates nothing (``not_separated``, ``unknown``) a *guided* search of
``witness_unresolved`` seconds: PRM whose samples include points around the traced boundary
(the seeds and crossing points), pushed up the clearance into the middle of the narrow
passages there. A found path makes the verdict ``feasible``.

The plain search runs as restarts (:func:`nopath.evidence.witness.plan_attempts`), numbered
across the slices: the slice after the trace goes on with new seeds instead of replaying the
search that failed before it.
"""

from __future__ import annotations

import time

import numpy as np

from nopath._optional import available
from nopath.certificate.config import CertifyConfig
from nopath.cspace.problem import Problem
from nopath.evidence.witness import PlanConfig, plan_attempts, plan_problem
from nopath.notes import Note

#: Hints repeated at the start and the goal: samples near them connect the endpoints, which
#: often sit in narrow places themselves (a joint limit, a tight goal).
_ENDPOINT_HINTS = 300


class WitnessSearch:
    """Witness-path search for one problem, run in slices of a total budget."""

    def __init__(self, prob: Problem, config: CertifyConfig, seed: int, notes: list[Note]):
        self.prob = prob
        self.config = config
        self.seed = seed
        self.used = 0.0
        self.seconds = 0.0
        self.result = None
        self.disabled: str | None = None
        self.guided_ran = False
        self.attempts = 0
        if config.witness_time <= 0:
            self.disabled = "disabled (witness_time = 0)"
        elif prob.lipschitz is None:
            self.disabled = "not run: fn has no Lipschitz bound for the dense re-check"
        elif not available("ompl"):
            self.disabled = "not run: OMPL is not installed (pip install 'nopath[plan]')"
            notes.append(
                Note(
                    "witness_unavailable",
                    "no witness search ran: OMPL is not installed (pip install 'nopath[plan]')",
                )
            )

    @property
    def found(self) -> bool:
        """True once a verified path was found."""
        return self.result is not None and bool(self.result.found)

    @property
    def left(self) -> float:
        """Seconds of the budget not spent yet."""
        return self.config.witness_time - self.used

    def run(self, seconds: float) -> None:
        """Search for up to ``seconds`` more (nothing when disabled, done or too short)."""
        if self.disabled or seconds <= 1e-3 or self.found:
            return
        self._say(f"witness search: {self.config.witness_planner}, up to {seconds:.1f} s")
        t0 = time.perf_counter()
        self.result, self.attempts = plan_attempts(
            self.prob,
            planner=self.config.witness_planner,
            time=float(seconds),
            seed=self.seed,
            attempt=self.attempts,
        )
        self.used += float(seconds)
        self.seconds += time.perf_counter() - t0

    def guided(self, hints: np.ndarray) -> None:
        """The guided search after an unresolved trace (module docstring)."""
        seconds = self.config.witness_unresolved
        if self.disabled or seconds <= 1e-3 or self.found:
            return
        self._say(
            f"witness search: PRM guided by the traced boundary (the trace separated nothing), "
            f"up to {seconds:.0f} s"
        )
        t0 = time.perf_counter()
        res = guided_plan(self.prob, hints, float(seconds), self.seed)
        self.used += float(seconds)
        self.seconds += time.perf_counter() - t0
        self.guided_ran = True
        self.result = res

    def _say(self, msg: str) -> None:
        if self.config.stage is not None:
            self.config.stage(msg)

    def summary(self) -> dict:
        """What the search did, for the certificate."""
        if self.disabled:
            return {"ran": False, "reason": self.disabled}
        if self.result is None:
            return {"ran": False, "reason": "not needed"}
        r = self.result
        bound = None if r.min_clearance_bound is None else float(r.min_clearance_bound)
        return {
            "ran": True,
            "planner": r.planner,
            "guided": self.guided_ran,
            "attempts": self.attempts,
            "found": bool(r.found),
            "budget": float(self.used),
            "min_clearance_bound": bound,
            "waypoints": None if r.path is None else len(r.path),
            "checked": int(r.checked),
            "reason": r.reason,
        }


def guided_plan(prob: Problem, hints: np.ndarray, seconds: float, seed: int):
    """PRM for ``seconds`` whose sampler also draws around ``hints`` (K, d) points near the
    obstacle boundary and around copies of the start and the goal (a ``PlanResult``)."""
    pts = np.concatenate(
        [np.asarray(hints, dtype=np.float64).reshape(-1, prob.dim)]
        + [np.repeat(q[None], _ENDPOINT_HINTS, axis=0) for q in (prob.start, prob.goal)]
    )
    # Certified motions: this search is for passages narrower than a sampled check's spacing.
    cfg = PlanConfig(hints=pts, motion_spacing_m=None)
    return plan_problem(prob, planner="prm", time=seconds, seed=seed, config=cfg)
