"""The certification pipeline: named stages from a :class:`~nopath.cspace.Problem` to a verdict.

:func:`certify_problem` reads top-down (paper Alg. 1-3; ``docs/architecture.md`` §4):

1. witness slice — a short path search first (feasible problems are often solved at once);
2. seeds — the sampled start→goal segment and the ray seeds from its inside midpoints;
3. domain — the traced function and box (joint limits grown and clamped, cuts kept);
4. parity walks — PL walks of the segment (free anchors) and of one loop per continuous joint;
5. trace — frontier tracing of the components those seeds lie on;
6. attribution — parities, cut faces and obstacles per component, the separating set;
7. verdict — ``infeasible`` / ``not_separated`` / ``unknown`` and why;
8. witness rest — after ``infeasible``, the rest of the path-search budget (a path wins).

Continuous joints: the configuration space is a circle in those coordinates and the trace runs
in the cut box of one period. A set of components separates start from goal *on the torus*
only if none reaches a cut face and every loop round a continuous coordinate crosses it an even
number of times (mod-2 duality; see :mod:`nopath.certificate.attribution`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from nopath.certificate.attribution import Attribution, attribute
from nopath.certificate.config import CertifyConfig
from nopath.certificate.memory import StageMemory
from nopath.certificate.parity import ParityWalks, walk_parity
from nopath.certificate.reasons import (
    CONTINUOUS_JOINT_WRAP,
    ENDPOINT_WITHIN_ONE_CELL,
    SAMPLED_PARITY_UNCONFIRMED,
    UNATTRIBUTED_CROSSINGS,
    check_reason,
)
from nopath.certificate.result import Certificate
from nopath.certificate.seeds import inside_midpoints, ray_seeds
from nopath.certificate.witness_search import WitnessSearch
from nopath.cspace.lines import SegmentCrossings, segment_crossings
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.notes import Note
from nopath.proof import Proof, ProofConfig, prove
from nopath.tolerances import DOMAIN_MARGIN_FACTOR
from nopath.triangulation.lattice import Lattice
from nopath.triangulation.trace import TraceConfig, TraceResult, trace_components

#: From this dimension on a certificate carries the ``dimension_cost`` note.
COSTLY_DIM = 7


@dataclass(frozen=True, eq=False)
class Domain:
    """The traced function and box (stage 3)."""

    fn: object
    """fn at the nearest point of the joint-limit box, periodic coordinates wrapped."""
    lower: np.ndarray
    """(d,) traced box, grown in the bounded coordinates."""
    upper: np.ndarray
    """(d,) traced box."""


@dataclass(frozen=True, eq=False)
class Verdict:
    """The traced answer (stage 7): verdict and, for ``unknown``, the reason."""

    verdict: str
    incomplete: str | None = None
    """None, or a code of :data:`nopath.certificate.reasons.UNKNOWN_REASONS`."""

    def __post_init__(self) -> None:
        check_reason(self.incomplete)


def certify_problem(
    problem: Problem,
    resolution: float | None = None,
    rays: int | None = None,
    seed: int = 0,
    config: CertifyConfig | None = None,
    *,
    tracer=None,
) -> Certificate:
    """Certify whether the goal of ``problem`` is separated from its start, and by what.

    ``resolution`` and ``rays`` default to the problem's own. ``tracer`` replaces
    :func:`~nopath.triangulation.trace.trace_components` in stage 5 (same arguments, same
    result: the batch room's trace cache). Returns a :class:`Certificate`.
    """
    t0 = time.perf_counter()
    cfg = config or CertifyConfig()
    res, rays, seed = _options(problem, resolution, rays, seed)
    run = _Run(problem, cfg, Lattice.create(problem.dim, res, seed=seed), rays, seed, t0)
    run.tracer = tracer or trace_components
    run.note_resolution()
    run.note_dimension()
    run.witness_slice(min(cfg.witness_first, cfg.witness_time))  # 1. witness slice
    if run.witness.found:
        run.note("witness_before_trace", "the witness planner found a path before tracing")
        return run.finish(Verdict("feasible"))
    seg = run.segment()  # 2. seeds
    if len(seg.t) == 0:
        run.note(
            "no_segment_crossing",
            f"the straight segment start→goal has no sign change of fn at {seg.samples} "
            "samples: start and goal are not separated",
        )
        return run.finish(Verdict("not_separated"))
    rseeds = run.ray_seeds(seg)
    dom = run.domain()  # 3. domain
    walks = run.parity_walks(dom)  # 4. parity walks
    trace = run.trace(dom, walks, seg, rseeds)  # 5. trace
    att = attribute(problem, trace, walks)  # 6. attribution
    run.note_attribution(att)
    verdict = run.verdict(trace, walks, att, seg)  # 7. verdict
    return run.finish(verdict, trace, att, walks)  # 8. witness rest


def _options(problem: Problem, resolution, rays, seed) -> tuple[float, int, int]:
    res = problem.resolution if resolution is None else resolution
    try:
        res = float(res)
    except (TypeError, ValueError) as exc:
        raise InputError(f"resolution must be a number, got {res!r}") from exc
    if not (math.isfinite(res) and res > 0):
        raise InputError(f"resolution must be a finite number > 0, got {res}")
    rays = problem.rays if rays is None else rays
    if isinstance(rays, bool) or not isinstance(rays, int | np.integer) or rays < 0:
        raise InputError(f"rays must be an integer >= 0, got {rays!r}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise InputError(f"seed must be an integer, got {seed!r}")
    return res, int(rays), int(seed)


class _Run:
    """The state one certification carries between its stages (timings, counts, notes)."""

    def __init__(self, prob: Problem, config: CertifyConfig, lattice: Lattice, rays, seed, t0):
        self.prob, self.config, self.lattice = prob, config, lattice
        self.rays, self.seed, self.t0 = rays, seed, t0
        extra = config.witness_hints
        if extra is not None and extra.shape[1] != prob.dim:
            raise InputError(
                f"witness_hints have {extra.shape[1]} coordinates, the problem has {prob.dim}"
            )
        self.notes: list[Note] = list(prob.notes)
        self.fn_evals = 2  # the endpoint check
        self.n_seeds = 0
        self.n_segment = 0
        self.seg_crossings = 0
        self.t_seed = time.perf_counter()
        self.t_seed_end = self.t_seed
        self.witness = WitnessSearch(prob, config, seed, self.notes)
        self.memory = StageMemory()
        self.hints = np.zeros((0, prob.dim))
        self.tracer = trace_components

    def note(self, code: str, message: str) -> None:
        self.notes.append(Note(code, message))

    def note_dimension(self) -> None:
        """A 7-D trace is expensive: say so, with what bounds it and the way out."""
        d = self.prob.dim
        if d < COSTLY_DIM:
            return
        cfg = self.config
        mem = cfg.max_memory_bytes
        mem_txt = "half the machine's memory" if mem is None else f"{mem / 2**30:.3g} GiB"
        sec = "no time limit" if not math.isfinite(cfg.max_seconds) else f"{cfg.max_seconds:g} s"
        self.note(
            "dimension_cost",
            f"{d}-D configuration space: the traced boundary grows like (1/resolution)^{d - 1} "
            f"and each crossing edge lies in up to {2**d - 2} triangles, so tracing may take "
            f"hours; it is bounded by max_memory_bytes ({mem_txt}), max_seconds ({sec}) and "
            "max_edges, and ends 'unknown' when one runs out. Locking joints (scenario field "
            "'locked') traces a lower-dimensional sub-problem",
        )

    def note_resolution(self) -> None:
        lm, res = self.prob.lambda_max, self.lattice.resolution
        if lm is not None and res > lm:
            self.note(
                "resolution_above_lambda_max",
                f"resolution {res:g} exceeds the heuristic lambda_max {lm:.3g}: thin obstacles "
                "may be missed",
            )

    # -- stages -------------------------------------------------------------------------
    def witness_slice(self, seconds: float) -> None:
        """Stage 1: the first slice of the witness search."""
        self.memory.begin()
        self.witness.run(seconds)
        self.memory.end("witness")

    def segment(self) -> SegmentCrossings:
        """Sampled crossings of the start→goal segment (Alg. 1, line 1)."""
        p = self.prob
        self.memory.begin()
        self.t_seed = time.perf_counter()
        length = float(np.linalg.norm(p.goal - p.start))
        samples = max(
            int(self.config.line_samples), math.ceil(2.0 * length / self.lattice.resolution) + 1
        )
        seg = segment_crossings(p.fn, p.start, p.goal, samples)
        self.fn_evals += seg.fn_evals
        self.seg_crossings = len(seg.t)
        self.t_seed_end = time.perf_counter()
        self.memory.end("seeding")
        return seg

    def ray_seeds(self, seg: SegmentCrossings) -> np.ndarray:
        """Ray seeds from the inside midpoints of the sampled segment (Alg. 1, lines 2-6)."""
        p = self.prob
        mids = inside_midpoints(seg, p.start, p.goal)
        rng = np.random.default_rng(self.seed)
        step = 0.5 * self.lattice.resolution
        rseeds, n = ray_seeds(p.fn, mids, self.rays, p.lower, p.upper, step, rng)
        self.fn_evals += n
        return rseeds

    def domain(self) -> Domain:
        """The traced function and box.

        With ``domain_margin``, the box is grown by one simplex diameter in every bounded
        coordinate and fn is evaluated at the nearest point of the joint-limit box (fn o
        clamp). Every simplex meeting the box is then whole, so crossings next to a joint
        limit are attributed; and clamping maps free paths of the grown box onto free paths of
        the box (it is 1-Lipschitz and keeps fn), so the grown box has exactly the connectivity
        of the joint-limit box. Continuous coordinates keep the cut box (their faces are
        identified, not limits) and fn sees them wrapped into it.
        """
        p = self.prob
        d = p.dim
        fn_t = _clamped(p.fn, p.lower, p.upper, p.periodic)
        if not self.config.domain_margin:
            return Domain(fn_t, p.lower, p.upper)
        m = (d + 1) // 2
        diameter = self.lattice.resolution * math.sqrt(2.0 * m * (d + 1 - m) / (d + 1))
        grow = np.where(p.periodic, 0.0, diameter * DOMAIN_MARGIN_FACTOR)
        return Domain(fn_t, p.lower - grow, p.upper + grow)

    def parity_walks(self, dom: Domain) -> ParityWalks:
        """PL walks of the segment and of the loops (see :mod:`nopath.certificate.parity`)."""
        walks = walk_parity(self.prob, self.lattice, dom.fn, dom.lower, dom.upper)
        self.fn_evals += walks.fn_evals
        self.notes.extend(walks.notes)
        self.n_segment = walks.n_segment
        self.t_seed_end = time.perf_counter()
        self.memory.end("seeding")  # the peak since the segment began: rays and domain too
        self.memory.begin()  # the trace stage: tracing, attribution, verdict
        return walks

    def trace(self, dom: Domain, walks: ParityWalks, seg, rseeds) -> TraceResult:
        """Frontier tracing from the parity seeds (segment, loops, the sampled crossings in
        ``"sampled"`` mode), then the ray seeds; stops early once parity is settled."""
        cfg = self.config
        par = walks.seeds
        if cfg.parity == "sampled":
            par = np.concatenate([walks.seeds, seg.points])
        self.n_parity_total = len(par)
        seeds = np.concatenate([par, rseeds]) if len(rseeds) else par
        n_seg = walks.n_segment

        def settled(roots: np.ndarray) -> str | None:
            # components only merge as tracing goes on, and a sum of even ones is even
            odd = _odd_sets(roots, n_seg)
            return None if odd is None or odd.any() else "parity_settled"

        def focus(roots: np.ndarray) -> np.ndarray:
            return odd_segment_seeds(roots, n_seg)

        def separated(roots: np.ndarray, is_open: np.ndarray) -> str | None:
            return "separated" if closed_odd_set(roots, is_open, n_seg) else None

        # Without continuous joints a whole component crossed an odd number of times separates
        # on its own (attribution's rule), and no later edge changes it: the verdict is settled.
        on = cfg.early_stop and cfg.settle and not np.any(self.prob.periodic)
        settle = separated if on else None

        memory = {} if cfg.max_memory_bytes is None else {"max_memory_bytes": cfg.max_memory_bytes}
        trace = self.tracer(
            dom.fn,
            self.lattice,
            dom.lower,
            dom.upper,
            seeds,
            TraceConfig(
                max_edges=int(cfg.max_edges),
                max_seconds=float(cfg.max_seconds),
                refine=bool(cfg.refine),
                stream=bool(cfg.stream),
                progress=cfg.progress,
                stop=settled if cfg.early_stop else None,
                settle=settle,
                focus=focus if cfg.early_stop and cfg.focus else None,
                **memory,
            ),
        )
        self.fn_evals += int(trace.fn_evals)
        self.n_seeds = len(seeds)
        self.hints = seeds if trace.points is None else np.concatenate([seeds, trace.points])
        if trace.stopped == "parity_settled":
            self.note(
                "parity_settled",
                f"tracing stopped after {trace.layers} layers: every component the segment "
                "crosses already had even parity, and merging components cannot make it odd "
                "(components are reported partially traced)",
            )
        if trace.stopped == "separated":
            self.note(
                "separation_settled",
                f"tracing stopped after {trace.layers} layers: a component the segment crosses "
                "an odd number of times was traced to its end, and no further tracing can change "
                "it (the components still open are reported partially traced)",
            )
        return trace

    def note_attribution(self, att: Attribution) -> None:
        if att.unattributed:
            self.note(
                "unattributed_crossings",
                f"{att.unattributed} segment crossing(s) fell in simplices without a traced "
                "crossing edge",
            )
        if att.inert_faces:
            names = ", ".join(att.inert_faces)
            self.note(
                "inert_joint_limits",
                f"the separating surface also meets the limits of {names}, which only spin "
                "solids symmetric about their axes: the obstacle region does not depend on "
                "them, so widening those limits cannot open a path and they are not culprits",
            )
        per = np.flatnonzero(self.prob.periodic)
        if len(per):
            names = ", ".join(self.prob.joint_names[i] for i in per)
            self.note(
                "continuous_joint_loops",
                f"continuous joint(s) {names}: a loop round each, through the start, was "
                "walked; a separating set must not reach the cut faces and must be crossed an "
                "even number of times by every loop",
            )

    def verdict(self, trace: TraceResult, walks: ParityWalks, att: Attribution, seg) -> Verdict:
        """The traced verdict; an ``unknown`` says why (the first reason that applies)."""
        if trace.incomplete is not None:
            return Verdict("unknown", trace.incomplete)
        if att.unattributed:
            return Verdict("unknown", UNATTRIBUTED_CROSSINGS)
        if walks.endpoint_inside:
            return Verdict("unknown", ENDPOINT_WITHIN_ONE_CELL)
        if self.config.parity == "sampled" and self._sampled_disagrees(trace, walks, att):
            return Verdict("unknown", SAMPLED_PARITY_UNCONFIRMED)
        if att.separating:
            if att.loops_unattributed:
                return Verdict("unknown", UNATTRIBUTED_CROSSINGS)
            return Verdict("infeasible")
        if att.odd:
            self.note(
                "continuous_joint_wrap",
                "a traced component separates the cut box, but it reaches the cut faces of a "
                "continuous joint or is crossed an odd number of times by a loop round one: a "
                "path may go round the other way, so this cannot be certified",
            )
            return Verdict("unknown", CONTINUOUS_JOINT_WRAP)
        return Verdict("not_separated")

    def _sampled_disagrees(self, trace, walks, att) -> bool:
        """The paper's sampled parity claims a separation the PL parity does not confirm."""
        sc = np.asarray(trace.seed_component, dtype=np.int64)
        s = sc[len(walks.seeds) : self.n_parity_total]
        s = s[s >= 0]
        sampled_odd = bool(np.any(np.bincount(s) % 2 == 1)) if s.size else False
        if sampled_odd != bool(att.separating):
            self.note(
                "sampled_parity_unconfirmed",
                "the sampled segment crossings (the paper's query) and the PL parity disagree; "
                "only the PL parity decides a verdict",
            )
        return sampled_odd and not att.separating

    def _guided_hints(self) -> np.ndarray:
        """The guided search's hints: the seeds and traced boundary points, then the
        configuration's ``witness_hints``."""
        extra = self.config.witness_hints
        if extra is None:
            return self.hints
        return np.concatenate([self.hints.reshape(-1, self.prob.dim), extra])

    def finish(self, verdict: Verdict, trace=None, att=None, walks=None) -> Certificate:
        """The witness rest (after ``infeasible``), then the certificate."""
        traced = verdict.verdict
        t_trace_end = time.perf_counter()
        if trace is not None:
            self.memory.end("trace")
        proof = None
        if traced == "infeasible" and self.config.prove:
            self.memory.begin()
            proof = self.prove()
            self.memory.end("proof")
        t_proof_end = time.perf_counter()
        self.memory.begin()
        if traced == "infeasible" and not (proof is not None and proof.proven):
            self.witness.run(self.witness.left)
        elif traced in ("not_separated", "unknown"):
            self.witness.guided(self._guided_hints())
        self.memory.end("witness")
        final = traced
        if self.witness.found:
            if traced == "infeasible":
                self.note(
                    "separated_but_path_exists",
                    f"separated at resolution {self.lattice.resolution:g}, but a path exists: "
                    "a passage is narrower than the resolution",
                )
            final = "feasible"
            if verdict.incomplete is not None:
                self.note(
                    "trace_incomplete",
                    f"the trace stopped early ({verdict.incomplete}); the verified path decides",
                )
        p = self.prob
        return Certificate(
            verdict=final,
            culprits=att.culprits if (final == "infeasible" and att is not None) else [],
            components=[] if att is None else att.components,
            timings={
                "seeding": self.t_seed_end - self.t_seed,
                "trace": (t_trace_end - self.t_seed_end) if trace is not None else 0.0,
                "witness": self.witness.seconds,
                "proof": t_proof_end - t_trace_end,
                "total": time.perf_counter() - self.t0,
            },
            peak_rss=self.memory.result(),
            resolution=self.lattice.resolution,
            circumradius=self.lattice.circumradius,
            lambda_max=p.lambda_max,
            lambda_max_sampled=p.lambda_max_sampled,
            edges=0 if trace is None else int(trace.edges),
            fn_evals=self.fn_evals,
            incomplete=None if final == "feasible" else verdict.incomplete,
            seed=self.seed,
            segment_crossings=self.seg_crossings,
            parity_crossings=self.n_segment,
            parity=self.config.parity,
            rays=self.rays,
            trace_seeds=self.n_seeds,
            notes=self.notes,
            dim=p.dim,
            start=p.start.tolist(),
            goal=p.goal.tolist(),
            trace=trace,
            lattice=self.lattice,
            path=self.witness.result.path if final == "feasible" else None,
            witness=self.witness.summary(),
            traced_verdict=None if trace is None and traced == "feasible" else traced,
            continuous=np.flatnonzero(p.periodic).tolist(),
            model=p.model,
            problem=p.name,
            proof=proof,
        )

    def prove(self) -> Proof:
        """Stage 8a: the resolution-free proof search (``CertifyConfig.prove``)."""
        cfg = self.config
        if cfg.stage is not None:
            cfg.stage(f"proof search: up to {cfg.proof_time:g} s")
        proof = prove(
            self.prob,
            cfg.proof_resolution or self.lattice.resolution,
            self.seed,
            ProofConfig(time_budget=cfg.proof_time),
            progress=cfg.stage,
        )
        if proof.proven:
            # the resolution warning no longer bears on the verdict
            self.notes[:] = [
                Note(
                    n.code,
                    n.message + " (irrelevant to the proof, which holds at every resolution)",
                )
                if n.code == "resolution_above_lambda_max"
                else n
                for n in self.notes
            ]
            self.note(
                "proven",
                f"proven infeasible for the collision model at every resolution (level set at "
                f"depth {proof.epsilon:.3g} m, "
                f"{proof.data.leaves if proof.data is not None else proof.leaves:,} cells, "
                f"worst bound {proof.worst_margin:+.2g} m)",
            )
        else:
            self.note("not_proven", f"no resolution-free proof: {proof.failed}")
        return proof


def odd_segment_seeds(roots: np.ndarray, n_seg: int) -> np.ndarray:
    """The targets of focused tracing: the segment seeds (the first ``n_seg`` of ``roots``,
    each seed's set, -1 for a seed without an edge) that lie in sets holding an odd number of
    them. Empty unless they lie in two or more such sets and every segment seed has an edge
    (the early stop waits for both)."""
    odd = _odd_sets(roots, n_seg)
    if odd is None or np.count_nonzero(odd) < 2:
        return np.zeros(0, np.int64)
    return np.flatnonzero(odd[np.asarray(roots[:n_seg], dtype=np.int64)])


def closed_odd_set(roots: np.ndarray, is_open: np.ndarray, n_seg: int) -> bool:
    """Some set holding an odd number of the ``n_seg`` segment seeds (the first of ``roots``)
    has no edge left to expand (``is_open`` (K,) False): a whole component that separates."""
    odd = _odd_sets(roots, n_seg)
    if odd is None:
        return False
    r = np.asarray(roots[:n_seg], dtype=np.int64)
    return bool(np.any(odd[r] & ~np.asarray(is_open[:n_seg], dtype=bool)))


def _odd_sets(roots: np.ndarray, n_seg: int) -> np.ndarray | None:
    """Per set (indexed by root), whether it holds an odd number of the ``n_seg`` segment
    seeds (the first ``n_seg`` of ``roots``); None when there are none or one has no edge
    (-1), so that parity cannot be read yet."""
    r = np.asarray(roots[:n_seg], dtype=np.int64)
    if n_seg == 0 or np.any(r < 0):
        return None
    return np.bincount(r) % 2 == 1


def _clamped(fn, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray):
    """``fn`` at the nearest point of the box (bounded coordinates) with the periodic
    coordinates taken into [lower, upper) (same Lipschitz bound)."""
    per = np.asarray(periodic, dtype=bool)
    period = upper - lower

    def fn_clamped(Q):
        X = np.clip(Q, lower, upper)
        if per.any():
            X[:, per] = lower[per] + np.mod(Q[:, per] - lower[per], period[per])
        return fn(X)

    return fn_clamped
