"""A function of the configuration along a straight segment: sign changes, refined.

Paper Alg. 1, line 1: sample the segment start→goal with spacing below the lattice resolution
and refine each sign change of ``f`` by regula falsi. Used by the certificate (seeds) and by
the SVM baseline.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nopath.cspace.evaluate import Fn, evaluate


@dataclass(frozen=True)
class SegmentCrossings:
    """Sign changes of ``f`` along the straight segment, refined by regula falsi."""

    t: np.ndarray
    """(k,) float64 segment parameters in (0, 1) of the crossings, increasing."""
    points: np.ndarray
    """(k, d) float64 crossing configurations ``start + t (goal - start)``."""
    entering: np.ndarray
    """(k,) bool: True where the segment enters C_obs (f goes from > 0 to <= 0)."""
    obstacle_ids: np.ndarray
    """(k,) int64 obstacle id reported by ``fn`` at the inside end of each bracket."""
    samples: int
    """Number of segment samples evaluated."""
    fn_evals: int
    """Configurations evaluated (samples plus refinement steps)."""


def _regula_falsi(
    fn: Fn, a: np.ndarray, b: np.ndarray, fa: np.ndarray, fb: np.ndarray, iters: int
) -> tuple[np.ndarray, int]:
    """Batched Illinois regula falsi on brackets of points ``a`` (k, d), ``b`` (k, d).

    ``fa`` and ``fb`` have opposite inside/outside status (sign rule ``f <= 0`` is inside).
    Returns the refined points (k, d) and the number of evaluations made. The bracket keeps its
    sign property at every step, so the answer always lies between an inside and an outside point.
    """
    a = a.copy()
    b = b.copy()
    fa = fa.copy()
    fb = fb.copy()
    evals = 0
    side_a = np.zeros(len(a), dtype=np.int8)
    for _ in range(iters):
        denom = fa - fb
        w = np.where(np.abs(denom) > 0, fa / np.where(denom == 0, 1.0, denom), 0.5)
        w = np.clip(w, 0.0, 1.0)
        c = a + w[:, None] * (b - a)
        fc, _ = evaluate(fn, c)
        evals += len(c)
        same_as_a = (fc <= 0) == (fa <= 0)
        # Illinois modification: halve the stale endpoint's value when it is kept twice.
        keep_b_twice = same_as_a & (side_a == 1)
        keep_a_twice = ~same_as_a & (side_a == -1)
        fb = np.where(keep_b_twice, fb * 0.5, fb)
        fa = np.where(keep_a_twice, fa * 0.5, fa)
        a = np.where(same_as_a[:, None], c, a)
        fa = np.where(same_as_a, fc, fa)
        b = np.where(same_as_a[:, None], b, c)
        fb = np.where(same_as_a, fb, fc)
        side_a = np.where(same_as_a, 1, -1).astype(np.int8)
    denom = fa - fb
    w = np.where(np.abs(denom) > 0, fa / np.where(denom == 0, 1.0, denom), 0.5)
    return a + np.clip(w, 0.0, 1.0)[:, None] * (b - a), evals


def segment_crossings(
    fn: Fn, start: np.ndarray, goal: np.ndarray, samples: int, refine_iters: int = 30
) -> SegmentCrossings:
    """Sample ``samples`` equally spaced points on start→goal and refine every sign change.

    Paper Alg. 1, line 1. A crossing pair closer than the sample spacing can be missed; the
    piecewise-linear walk (:func:`pl_segment_walk`) is the robust parity query.
    """
    start = np.asarray(start, dtype=np.float64)
    goal = np.asarray(goal, dtype=np.float64)
    t = np.linspace(0.0, 1.0, int(samples))
    Q = start[None, :] + t[:, None] * (goal - start)[None, :]
    f, ids = evaluate(fn, Q)
    inside = f <= 0
    change = np.nonzero(inside[1:] != inside[:-1])[0]
    evals = len(Q)
    if len(change) == 0:
        d = len(start)
        return SegmentCrossings(
            t=np.zeros(0),
            points=np.zeros((0, d)),
            entering=np.zeros(0, dtype=bool),
            obstacle_ids=np.zeros(0, dtype=np.int64),
            samples=len(Q),
            fn_evals=evals,
        )
    ta, tb = t[change], t[change + 1]
    fa, fb = f[change], f[change + 1]
    # Refine in the 1-D parameter: points are affine in t, so refine t directly.
    seg = goal - start
    tt, n = _regula_falsi(
        lambda T: fn(start[None, :] + T[:, :1] * seg[None, :]),
        ta[:, None],
        tb[:, None],
        fa,
        fb,
        refine_iters,
    )
    evals += n
    tc = tt[:, 0]
    entering = ~inside[change]
    inside_ids = np.where(inside[change], ids[change], ids[change + 1])
    return SegmentCrossings(
        t=tc,
        points=start[None, :] + tc[:, None] * seg[None, :],
        entering=entering,
        obstacle_ids=inside_ids,
        samples=len(Q),
        fn_evals=evals,
    )
