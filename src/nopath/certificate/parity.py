"""The parity walks: where the start→goal segment (and each loop round a continuous joint)
crosses the piecewise-linear boundary, as seeds whose traced components get the counts.

The segment walk is the paper's parity query made robust (``docs/architecture.md`` §4): sign
changes of the PL interpolant along the segment, each inside one simplex, so each is attributed
to exactly one traced component. When an endpoint lies within one lattice cell of C_obs the
interpolant can be negative there; the walk then starts at a *free anchor*, a free lattice
vertex of the endpoint's simplex joined to it by a verified free segment. Continuous coordinates
add one loop each, through the start, that coordinate running once round the cut box."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nopath.certificate.seeds import pl_segment_walk
from nopath.cspace.evaluate import evaluate
from nopath.cspace.problem import Problem
from nopath.evidence.paths import check_path
from nopath.notes import Note
from nopath.tolerances import FREE_ANCHOR_SAMPLES
from nopath.triangulation.lattice import Lattice


@dataclass(frozen=True, eq=False)
class ParityWalks:
    """Parity seeds of the segment and of the loops, and what the walks found."""

    seeds: np.ndarray
    """(n_segment + loop seeds, d): the segment's parity seeds first, then each loop's."""
    n_segment: int
    """How many of ``seeds`` belong to the segment."""
    loop_slices: tuple[slice, ...]
    """Per continuous coordinate, the slice of ``seeds`` its loop produced."""
    endpoint_inside: bool
    """True when an endpoint stays within one cell of C_obs (no verified anchor): no verdict."""
    fn_evals: int
    """Configurations evaluated by the walks and the anchor checks."""
    notes: tuple[Note, ...]
    """What the walks had to do (anchors, endpoints next to C_obs)."""


def walk_parity(prob: Problem, lattice: Lattice, fn_t, lo_t, hi_t) -> ParityWalks:
    """PL walks of the segment (with free anchors where needed) and of one loop per continuous
    coordinate; ``fn_t`` on the box ``[lo_t, hi_t]`` is the traced function and domain."""
    notes: list[Note] = []
    evals = 0
    walk = pl_segment_walk(fn_t, lattice, prob.start, prob.goal)
    evals += walk.fn_evals
    anchor_unverified = False
    if walk.start_inside or walk.goal_inside:
        walk, n, anchor_unverified = _walk_from_anchors(
            prob, lattice, fn_t, lo_t, hi_t, walk, notes
        )
        evals += n
    endpoint_inside = bool(walk.start_inside or walk.goal_inside) or anchor_unverified
    if walk.start_inside or walk.goal_inside:
        which = " and ".join(
            n for n, flag in (("start", walk.start_inside), ("goal", walk.goal_inside)) if flag
        )
        notes.append(
            Note(
                "endpoint_near_obstacle",
                f"the {which} lies within one lattice cell of an obstacle in C-space (the "
                "interpolated boundary passes on the wrong side of it): refine the resolution",
            )
        )
    parts = [walk.seeds]
    slices = []
    at = len(walk.seeds)
    for i in np.flatnonzero(prob.periodic):
        a = prob.start.copy()
        b = prob.start.copy()
        a[i], b[i] = prob.lower[i], prob.upper[i]
        lw = pl_segment_walk(fn_t, lattice, a, b)
        evals += lw.fn_evals
        parts.append(lw.seeds)
        slices.append(slice(at, at + len(lw.seeds)))
        at += len(lw.seeds)
    return ParityWalks(
        seeds=np.concatenate(parts) if len(parts) > 1 else walk.seeds,
        n_segment=len(walk.seeds),
        loop_slices=tuple(slices),
        endpoint_inside=endpoint_inside,
        fn_evals=evals,
        notes=tuple(notes),
    )


def _walk_from_anchors(prob, lattice, fn_t, lo_t, hi_t, walk, notes):
    """Walk again from free anchors of the endpoints that lie next to C_obs.

    The interpolated boundary passes on the wrong side of such an endpoint. Walking instead from
    a free lattice vertex of its simplex that a free segment joins to it keeps the same free
    component, and the interpolant there equals fn > 0. Returns (walk, evaluations, whether an
    anchor was only sampled).
    """
    evals = 0
    unverified = False
    ends = [prob.start, prob.goal]
    for i, flag in enumerate((walk.start_inside, walk.goal_inside)):
        if not flag:
            continue
        anchor, n, verified = free_anchor(fn_t, lattice, ends[i], prob, lo_t, hi_t)
        evals += n
        if anchor is None:
            continue
        which = ("start", "goal")[i]
        if verified:
            notes.append(
                Note(
                    "endpoint_anchor",
                    f"the {which} lies within one lattice cell of an obstacle in C-space: parity "
                    f"is taken at the free lattice vertex {np.round(anchor, 4).tolist()}, "
                    f"joined to the {which} by a verified collision-free segment",
                )
            )
            ends[i] = anchor
        else:
            unverified = True
            notes.append(
                Note(
                    "anchor_sampled_only",
                    f"the {which} lies within one lattice cell of an obstacle in C-space and fn "
                    f"has no Lipschitz bound: the segment to a free lattice vertex was only "
                    f"sampled ({FREE_ANCHOR_SAMPLES} points), so it cannot decide the verdict",
                )
            )
    walk2 = pl_segment_walk(fn_t, lattice, ends[0], ends[1])
    evals += walk2.fn_evals
    if not (walk2.start_inside or walk2.goal_inside):
        walk = walk2
    return walk, evals, unverified


def free_anchor(fn, lattice: Lattice, q: np.ndarray, prob: Problem, lower, upper):
    """A free vertex of the simplex containing ``q`` joined to ``q`` by a free segment.

    With a Lipschitz bound the segment is certified by the dense check of
    :func:`nopath.evidence.paths.check_path` (on the clearance bound); without it,
    ``FREE_ANCHOR_SAMPLES`` samples along the segment must all be free (a heuristic: such an
    anchor is reported as sampled and never decides a verdict). Returns (vertex or None,
    evaluations, verified).
    """
    base, order = lattice.locate(q[None, :])
    verts = lattice.to_cartesian(lattice.simplex_vertices(base, order)[0])
    vals, _ = evaluate(fn, verts)
    evals = len(verts)
    in_box = np.all((verts >= lower) & (verts <= upper), axis=1)
    for j in np.argsort(-vals):
        if vals[j] <= 0:
            break
        if not in_box[j]:
            continue
        # A vertex in the grown margin: the traced function sees it at its nearest box point,
        # and the straight piece from there to the vertex is constant (it only leaves the box).
        target = np.clip(verts[j], prob.lower, prob.upper)
        if prob.lipschitz is not None:
            chk = check_path(prob.check_fn, np.stack([q, target]), float(prob.lipschitz))
            evals += int(chk.checked)
            if chk.valid:
                return verts[j], evals, True
        else:
            t = np.linspace(0.0, 1.0, FREE_ANCHOR_SAMPLES)[:, None]
            v, _ = evaluate(fn, q[None, :] + t * (verts[j] - q)[None, :])
            evals += len(t)
            if bool(np.all(v > 0)):
                return verts[j], evals, False
    return None, evals, False
