"""The piecewise-linear parity walk: one value per breakpoint, parity that never flips by rounding.

Oracle: for an affine ``f`` the PL interpolant on the lattice *is* ``f`` (linear interpolation
reproduces affine functions), so the segment crosses its zero set exactly once when ``f(start)``
and ``f(goal)`` have opposite signs and never otherwise. Hypothesis puts that zero exactly on a
breakpoint of the walk (a point where the segment passes from one simplex to the next), where the
two simplices' interpolants are equal mathematically but not always in the last bit: the walk
must still count an odd number of changes exactly when the end signs differ.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from nopath.certificate.seeds import _breakpoints, pl_segment_walk
from nopath.triangulation.lattice import Lattice


def _dense_pl(lattice: Lattice, fn, start, goal, n):
    """The PL interpolant at n points of the segment, by locating each point (independent of the
    walk's breakpoint bookkeeping)."""
    t = np.linspace(0.0, 1.0, n)
    X = start[None, :] + t[:, None] * (goal - start)[None, :]
    base, order = lattice.locate(X)
    V = lattice.simplex_vertices(base, order)  # (n, d+1, d)
    vals = fn(lattice.to_cartesian(V.reshape(-1, len(start)))).reshape(n, -1)
    Y = lattice.to_lattice(X)
    z = Y - base
    zs = np.take_along_axis(z, order, axis=1)
    d = len(start)
    lam = np.empty((n, d + 1))
    lam[:, 0] = 1.0 - zs[:, 0]
    lam[:, 1:d] = zs[:, :-1] - zs[:, 1:]
    lam[:, d] = zs[:, -1]
    return np.einsum("nv,nv->n", lam, vals)


@settings(max_examples=150, deadline=None)
@given(
    st.integers(2, 5),
    st.integers(0, 2**31 - 1),
    st.floats(0.05, 0.5),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e-17, -1e-17]),
    st.integers(0, 10**6),
)
def test_zero_on_a_breakpoint_keeps_the_parity(d, seed, res, eps, pick):
    rng = np.random.default_rng(seed)
    lattice = Lattice.create(d, res, seed=seed)
    start = rng.uniform(-1, 1, d)
    goal = rng.uniform(-1, 1, d)
    ys, yg = lattice.to_lattice(np.stack([start, goal]))
    t = _breakpoints(ys, yg)
    inner = t[(t > 0) & (t < 1)]
    if inner.size == 0:
        return
    tk = inner[pick % inner.size]
    x0 = start + tk * (goal - start)
    normal = rng.normal(size=d)

    def fn(X):
        return (X - x0) @ normal + eps

    walk = pl_segment_walk(fn, lattice, start, goal)
    ends_differ = walk.start_inside != walk.goal_inside
    assert len(walk.t) % 2 == int(ends_differ), (len(walk.t), walk.start_inside, walk.goal_inside)
    # the interpolant of an affine function is the function: the end signs are f's own
    f_ends = fn(np.stack([start, goal]))
    if min(abs(f_ends)) > 1e-9:
        assert walk.start_inside == (f_ends[0] <= 0) and walk.goal_inside == (f_ends[1] <= 0)
    assert np.all((walk.t >= 0) & (walk.t <= 1)) and np.all(np.diff(walk.t) >= 0)


@settings(max_examples=60, deadline=None)
@given(st.integers(2, 4), st.integers(0, 2**31 - 1))
def test_parity_matches_a_dense_evaluation_of_the_interpolant(d, seed):
    rng = np.random.default_rng(seed)
    lattice = Lattice.create(d, 0.2, seed=seed)
    c = rng.uniform(-0.5, 0.5, (3, d))
    r = rng.uniform(0.2, 0.6, 3)

    def fn(X):
        return np.min(np.linalg.norm(X[:, None, :] - c[None], axis=2) - r[None], axis=1)

    start = rng.uniform(-1, 1, d)
    goal = rng.uniform(-1, 1, d)
    walk = pl_segment_walk(fn, lattice, start, goal)
    dense = _dense_pl(lattice, fn, start, goal, 20001)
    ins = dense <= 0
    assert walk.start_inside == ins[0] and walk.goal_inside == ins[-1]
    assert len(walk.t) % 2 == int(ins[0] != ins[-1])
    # every sign change of the dense samples lies next to one the walk found
    change_t = np.flatnonzero(ins[1:] != ins[:-1]) / 20000.0
    for tc in change_t:
        assert np.min(np.abs(walk.t - tc)) < 2e-4, (tc, walk.t)
