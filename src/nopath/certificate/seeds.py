"""Seed points for tracing, and the crossing-parity walk along the start→goal segment.

Paper Alg. 1: sample the straight segment start→goal with spacing below the lattice resolution,
refine each sign change of ``f`` by regula falsi (the *segment crossings*), then cast random
rays from the midpoint of every entry/exit pair and find the first boundary hit by Newton steps
with a bisection safeguard (the *ray seeds*). Ray seeds only add parallel fronts; they never
carry parity.

The robust parity query (``docs/architecture.md`` §4) walks the segment through the lattice
simplices it crosses and counts the sign changes of the *piecewise-linear interpolant* of ``f``
(the function the traced manifold actually represents). Each sign change happens inside one
simplex whose vertices have mixed signs, so that simplex owns crossing edges and the change is
attributed to exactly one traced component. Seeds are the interior midpoints of those simplex
pieces.

All functions are pure: arrays in, arrays out; ``fn`` is the only callback.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from nopath.cspace.evaluate import evaluate
from nopath.cspace.lines import SegmentCrossings
from nopath.triangulation.lattice import Lattice

Fn = Callable[[np.ndarray], object]


def inside_midpoints(
    crossings: SegmentCrossings, start: np.ndarray, goal: np.ndarray
) -> np.ndarray:
    """Midpoints (m, d) of each entry/exit pair of segment crossings (inside C_obs; Alg. 1, line 2).

    Pairs are consecutive crossings (t_i, t_{i+1}) where the segment enters at t_i; start and goal
    are free, so crossings alternate enter/exit.
    """
    start = np.asarray(start, dtype=np.float64)
    goal = np.asarray(goal, dtype=np.float64)
    t = crossings.t
    mids = [
        0.5 * (t[i] + t[i + 1])
        for i in range(len(t) - 1)
        if crossings.entering[i] and not crossings.entering[i + 1]
    ]
    m = np.asarray(mids, dtype=np.float64)
    return start[None, :] + m[:, None] * (goal - start)[None, :]


def ray_seeds(
    fn: Fn,
    midpoints: np.ndarray,
    rays: int,
    lower: np.ndarray,
    upper: np.ndarray,
    step: float,
    rng: np.random.Generator,
    newton_iters: int = 20,
) -> tuple[np.ndarray, int]:
    """First boundary hits of ``rays`` random rays cast from each inside midpoint (Alg. 1, l. 4-6).

    Each ray is marched at spacing ``step`` (below the resolution) until ``f`` turns positive or the
    ray leaves the box; the bracket found is refined by Newton steps on a finite-difference slope,
    falling back to bisection whenever a Newton step would leave the bracket. Rays that leave the
    box without a hit give no seed. Returns (seeds (s, d), fn evaluations).
    """
    midpoints = np.asarray(midpoints, dtype=np.float64).reshape(-1, len(lower))
    d = len(lower)
    if rays <= 0 or len(midpoints) == 0:
        return np.zeros((0, d)), 0
    dirs = rng.standard_normal((len(midpoints), rays, d))
    dirs /= np.linalg.norm(dirs, axis=2, keepdims=True)
    origins = np.repeat(midpoints, rays, axis=0)
    dirs = dirs.reshape(-1, d)
    idx, lo, hi, evals = _march_rays(fn, origins, dirs, lower, upper, step)
    if len(idx) == 0:
        return np.zeros((0, d)), evals
    pts, n = _refine_rays(fn, origins[idx], dirs[idx], lo, hi, step, newton_iters)
    return pts, evals + n


def _march_rays(fn: Fn, origins, dirs, lower, upper, step: float):
    """March each ray at spacing ``step`` until ``f > 0`` or the box ends; returns (indices of
    the rays that hit, bracket lower and upper ray parameters (inside, outside), evaluations)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t_hi = np.where(
            dirs > 0, (upper - origins) / dirs, np.where(dirs < 0, (lower - origins) / dirs, np.inf)
        )
    s_max = np.min(t_hi, axis=1)
    n_steps = int(np.ceil(np.max(s_max) / step)) + 1 if len(s_max) else 0
    found = np.zeros(len(origins), dtype=bool)
    s_lo = np.zeros(len(origins))
    s_hi = np.zeros(len(origins))
    prev_s = np.zeros(len(origins))
    prev_f, _ = evaluate(fn, origins)
    evals = len(origins)
    active = prev_f <= 0  # a midpoint must be inside; guard against numerical surprises
    for k in range(1, n_steps + 1):
        idx = np.nonzero(active & ~found)[0]
        if len(idx) == 0:
            break
        s = np.minimum(k * step, s_max[idx])
        f, _ = evaluate(fn, origins[idx] + s[:, None] * dirs[idx])
        evals += len(idx)
        hit = f > 0
        hi = idx[hit]
        found[hi] = True
        s_lo[hi] = prev_s[hi]
        s_hi[hi] = s[hit]
        prev_s[idx], prev_f[idx] = s, f
        # Rays that reached the box boundary without a hit are finished.
        active[idx[(~hit) & (s >= s_max[idx])]] = False
    idx = np.nonzero(found)[0]
    return idx, s_lo[idx], s_hi[idx], evals


def _refine_rays(fn: Fn, o, u, lo, hi, step: float, newton_iters: int):
    """Newton steps on a finite-difference slope inside each bracket [lo, hi] of the rays
    ``o + s u``, bisection whenever a step would leave it; (boundary points, evaluations)."""
    s = 0.5 * (lo + hi)
    h = 1e-7 * step
    evals = 0
    for _ in range(newton_iters):
        pts = np.concatenate([o + s[:, None] * u, o + (s + h)[:, None] * u])
        fv, _ = evaluate(fn, pts)
        evals += len(pts)
        fs, fsh = fv[: len(s)], fv[len(s) :]
        inside = fs <= 0
        lo = np.where(inside, s, lo)
        hi = np.where(inside, hi, s)
        slope = (fsh - fs) / h
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = s - fs / slope
        ok = np.isfinite(newton) & (newton > lo) & (newton < hi)
        s = np.where(ok, newton, 0.5 * (lo + hi))
    # The midpoint of the final bracket: a point on the boundary.
    return o + (0.5 * (lo + hi))[:, None] * u, evals


@dataclass(frozen=True)
class ParityWalk:
    """Sign changes of the piecewise-linear interpolant of ``f`` along start→goal."""

    seeds: np.ndarray
    """(k, d) interior points of the simplex pieces where the interpolant changes sign."""
    t: np.ndarray
    """(k,) segment parameters of the interpolant's zero in each of those pieces."""
    pieces: int
    """Number of simplex pieces the segment passes through."""
    start_inside: bool
    """True if the interpolant is <= 0 at the start (start within one lattice cell of C_obs)."""
    goal_inside: bool
    """True if the interpolant is <= 0 at the goal."""
    fn_evals: int
    """Distinct lattice vertices evaluated."""


def _breakpoints(ys: np.ndarray, yg: np.ndarray) -> np.ndarray:
    """Segment parameters where y(t) = ys + t (yg - ys) crosses a Freudenthal hyperplane.

    The Kuhn simplices of Z^d are cut out by the hyperplanes y_i = k and y_i - y_j = k (k integer).
    """
    d = len(ys)
    forms_a = [ys[i] for i in range(d)] + [ys[i] - ys[j] for i in range(d) for j in range(i + 1, d)]
    forms_b = [yg[i] for i in range(d)] + [yg[i] - yg[j] for i in range(d) for j in range(i + 1, d)]
    ts = [np.array([0.0, 1.0])]
    for a, b in zip(forms_a, forms_b, strict=True):
        if b == a:
            continue
        lo, hi = min(a, b), max(a, b)
        ks = np.arange(np.floor(lo) + 1, np.ceil(hi))
        ts.append((ks - a) / (b - a))
    t = np.unique(np.concatenate(ts))
    return t[(t >= 0.0) & (t <= 1.0)]


def pl_segment_walk(fn: Fn, lattice: Lattice, start: np.ndarray, goal: np.ndarray) -> ParityWalk:
    """Walk start→goal through the lattice simplices and find the interpolant's sign changes.

    Between consecutive breakpoints the segment lies in one simplex, where the interpolant is
    affine; its value at each breakpoint is the barycentric combination of the vertex values of
    the piece ending there (one value per breakpoint, shared by both pieces). A piece whose two
    end values have different inside/outside status contains exactly one zero of the
    interpolant, and its simplex has mixed vertex signs (up to rounding next to a face; a seed
    whose simplex has none is reported unattributed by the tracer, never miscounted).
    """
    start = np.asarray(start, dtype=np.float64)
    goal = np.asarray(goal, dtype=np.float64)
    d = len(start)
    ys, yg = lattice.to_lattice(np.stack([start, goal]))
    t = _breakpoints(ys, yg)
    tm = 0.5 * (t[:-1] + t[1:])
    mids = start[None, :] + tm[:, None] * (goal - start)[None, :]
    base, order = lattice.locate(mids)
    verts = lattice.simplex_vertices(base, order)  # (P, d+1, d)
    flat = verts.reshape(-1, d)
    uniq, inv = np.unique(flat, axis=0, return_inverse=True)
    vals, _ = evaluate(fn, lattice.to_cartesian(uniq))
    vv = vals[inv.reshape(-1)].reshape(len(mids), d + 1)
    # Barycentric coordinates of piece ends in their simplex: solve in lattice coordinates.
    ends = np.stack([t[:-1], t[1:]], axis=1)  # (P, 2)
    y_ends = ys[None, None, :] + ends[:, :, None] * (yg - ys)[None, None, :]  # (P, 2, d)
    # For a Kuhn simplex v0 + e_{o1} + ... : with z = y - v0, coordinates sorted by order give
    # barycentric weights lam_0 = 1 - z_{o1}, lam_k = z_{ok} - z_{o(k+1)}, lam_d = z_{od}.
    z = y_ends - base[:, None, :].astype(np.float64)
    zs = np.take_along_axis(z, np.repeat(order[:, None, :], 2, axis=1), axis=2)  # (P, 2, d)
    lam = np.empty((len(mids), 2, d + 1))
    lam[:, :, 0] = 1.0 - zs[:, :, 0]
    lam[:, :, 1:d] = zs[:, :, :-1] - zs[:, :, 1:]
    lam[:, :, d] = zs[:, :, -1]
    pl = np.einsum("pev,pv->pe", lam, vv)  # (P, 2) interpolant at piece ends
    # One value per breakpoint: a breakpoint shared by two pieces lies on their common face,
    # where both simplices' interpolants agree mathematically but not always in the last bit.
    # Computing it twice could drop or duplicate a sign change next to 0 and flip the parity;
    # with one value the changes telescope (their parity is that of the two end values), and a
    # change moved across a breakpoint by rounding stays in a simplex touching that face.
    b = np.concatenate([pl[:1, 0], pl[:, 1]]) if len(pl) else np.zeros(0)
    ins = b <= 0
    change = np.nonzero(ins[:-1] != ins[1:])[0]
    with np.errstate(divide="ignore", invalid="ignore"):
        w = b[change] / (b[change] - b[change + 1])
    w = np.clip(np.nan_to_num(w, nan=0.5), 0.0, 1.0)
    tz = ends[change, 0] + w * (ends[change, 1] - ends[change, 0])
    return ParityWalk(
        seeds=mids[change],
        t=tz,
        pieces=len(mids),
        start_inside=bool(b[0] <= 0) if len(b) else False,
        goal_inside=bool(b[-1] <= 0) if len(b) else False,
        fn_evals=len(uniq),
    )
