"""Dense-lattice flood fill (nopath.evidence.grid) against independent oracles.

* Enumeration: the evaluated vertices are exactly the lattice points of a generous integer cube
  whose Cartesian point lies in the closed box (brute force, no bounding-box arithmetic).
* Flood fill: a plain-Python BFS over the same vertex set and the adjacency y ~ y ± 1_S.
* Planar scenarios: a regular-grid flood fill with scipy.ndimage.label, on cases that keep their
  answer when the obstacles grow or shrink by a margin (so discretisation cannot flip them).
* Analytic regions with known answers (shells, walls, holes, windows) in d = 2, 3, 4.
"""

from __future__ import annotations

import itertools
from collections import deque
from pathlib import Path

import numpy as np
import pytest

from nopath.errors import InputError
from nopath.evidence.grid import GridResult, grid_connectivity
from nopath.scenarios import load_scenario
from nopath.triangulation.lattice import Lattice

DATA = Path(__file__).parent / "data"
OPEN = DATA / "plan_planar_open.yaml"


# ---------------------------------------------------------------------- analytic regions


def shell(radius=0.6, half=0.1):
    return lambda X: np.abs(np.linalg.norm(X, axis=1) - radius) - half


def shell_with_hole(radius=0.6, half=0.1, hole=0.3):
    """The shell minus a cylinder of radius ``hole`` around the +x0 axis (x0 > 0)."""

    def fn(X):
        base = np.abs(np.linalg.norm(X, axis=1) - radius) - half
        side = np.linalg.norm(X[:, 1:], axis=1)
        carve = np.where(X[:, 0] > 0, hole - side, -np.inf)
        return np.maximum(base, carve)

    return fn


def wall(half=0.1):
    return lambda X: np.abs(X[:, 0]) - half


def wall_with_window(half=0.1, window=0.35):
    return lambda X: np.maximum(np.abs(X[:, 0]) - half, window - np.linalg.norm(X[:, 1:], axis=1))


RES = {2: 0.05, 3: 0.06, 4: 0.1}

CASES = [
    # (name, fn factory, start x0, goal x0, connected)
    ("closed shell", shell, 0.0, 0.9, False),
    ("shell with wide hole", shell_with_hole, 0.0, 0.9, True),
    ("wall", wall, -0.6, 0.6, False),
    ("wall with window", wall_with_window, -0.6, 0.6, True),
]


@pytest.mark.parametrize("d", sorted(RES))
@pytest.mark.parametrize(("name", "make", "x_start", "x_goal", "expected"), CASES)
def test_analytic_known_answers(d, name, make, x_start, x_goal, expected):
    lo, hi = -np.ones(d), np.ones(d)
    start, goal = np.zeros(d), np.zeros(d)
    start[0], goal[0] = x_start, x_goal
    for seed in (0, 1):
        res = grid_connectivity(
            make(), resolution=RES[d], seed=seed, lower=lo, upper=hi, start=start, goal=goal
        )
        assert res.connected is expected, f"{name}, d={d}, seed={seed}: {res}"
        assert res.vertices >= res.free > 0
        assert res.components >= (1 if expected else 2), f"{name}, d={d}: {res.components}"


# ---------------------------------------------------------------------- enumeration and BFS


def _brute_vertices(lattice: Lattice, lo, hi) -> np.ndarray:
    """Every lattice point of a generous cube whose Cartesian point is in the closed box."""
    d = lattice.dim
    corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
    k = int(np.ceil(np.abs(lattice.to_lattice(corners)).max())) + 3
    Y = np.array(list(itertools.product(range(-k, k + 1), repeat=d)), dtype=np.int64)
    X = lattice.to_cartesian(Y)
    return Y[np.all((X >= lo) & (X <= hi), axis=1)]


def _bfs_oracle(lattice, fn, lo, hi, start, goal):
    """Plain-Python flood fill: (connected, free count, component count)."""
    d = lattice.dim
    Y = _brute_vertices(lattice, lo, hi)
    vals = fn(lattice.to_cartesian(Y))
    free = {tuple(y) for y, v in zip(Y.tolist(), vals, strict=True) if v > 0}
    steps = []
    for mask in range(1, 1 << d):
        s = tuple((mask >> i) & 1 for i in range(d))
        steps += [s, tuple(-x for x in s)]
    label = {}
    comps = 0
    for v0 in sorted(free):
        if v0 in label:
            continue
        comps += 1
        label[v0] = comps
        q = deque([v0])
        while q:
            v = q.popleft()
            for s in steps:
                w = tuple(a + b for a, b in zip(v, s, strict=True))
                if w in free and w not in label:
                    label[w] = comps
                    q.append(w)

    def cell(q):
        base, order = lattice.locate(q[None, :])
        return {tuple(v) for v in lattice.simplex_vertices(base, order)[0].tolist()} & free

    a = {label[v] for v in cell(start)}
    b = {label[v] for v in cell(goal)}
    return bool(a & b), len(free), comps, len(Y)


def _blobs(d, seed):
    """A random union of balls (free outside)."""
    rng = np.random.default_rng(seed)
    centres = rng.uniform(-1, 1, size=(6, d))
    radii = rng.uniform(0.15, 0.45, size=6)

    def fn(X):
        return np.min(np.linalg.norm(X[:, None, :] - centres[None], axis=2) - radii, axis=1)

    return fn


@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_flood_fill_matches_python_bfs(d, seed):
    res_l = 0.15 if d == 2 else 0.25
    lo, hi = -np.ones(d), np.ones(d) * 1.2
    fn = _blobs(d, seed)
    rng = np.random.default_rng(100 + seed)
    # start and goal: random free points
    P = rng.uniform(lo, hi, size=(200, d))
    P = P[fn(P) > 0.1]
    start, goal = P[0], P[1]
    lattice = Lattice.create(d, res_l, seed=seed)
    conn, n_free, comps, n_in = _bfs_oracle(lattice, fn, lo, hi, start, goal)
    res = grid_connectivity(
        fn, resolution=res_l, seed=seed, lower=lo, upper=hi, start=start, goal=goal
    )
    assert res.vertices == n_in, "evaluated vertices differ from brute-force enumeration"
    assert res.free == n_free, "free vertex counts differ"
    assert res.components == comps, f"components {res.components} != oracle {comps}"
    assert res.connected is conn, "connectivity differs from the Python BFS"


# ---------------------------------------------------------------------- planar scenarios


def _plain_grid_connected(sc, margin: float, h: float = 0.02) -> bool:
    """Regular-grid flood fill (8-neighbour) of {sdf > margin}; nearest grid points."""
    from scipy import ndimage

    axes = [np.arange(lo, hi + 1e-12, h) for lo, hi in zip(sc.lower, sc.upper, strict=True)]
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, sc.dof)
    values, _ = sc.sdf(G)
    free = values.reshape([len(a) for a in axes]) > margin
    lab, _ = ndimage.label(free, structure=np.ones((3,) * sc.dof))
    si = tuple(int(np.abs(a - s).argmin()) for a, s in zip(axes, sc.start, strict=True))
    gi = tuple(int(np.abs(a - g).argmin()) for a, g in zip(axes, sc.goal, strict=True))
    return bool(lab[si] > 0 and lab[si] == lab[gi])


@pytest.mark.parametrize(("scenario", "expected"), [("planar-2dof", False), (str(OPEN), True)])
def test_planar_matches_plain_grid(scenario, expected):
    sc = load_scenario(scenario)
    # The answer is robust: obstacles grown or shrunk by 2 cm do not change it.
    for margin in (-0.02, 0.0, 0.02):
        assert _plain_grid_connected(sc, margin) is expected, f"plain grid, margin {margin}"
    for seed in (0, 1):
        res = grid_connectivity(sc, resolution=0.05, seed=seed)
        assert isinstance(res, GridResult)
        assert res.connected is expected, f"{sc.name}, seed {seed}: {res}"


# ---------------------------------------------------------------------- errors


def test_refuses_above_max_vertices():
    with pytest.raises(InputError, match="max_vertices"):
        grid_connectivity("planar-2dof", resolution=0.01, max_vertices=1000)


def test_start_cell_blocked_is_an_error():
    d = 2

    # Free only in tiny disks around the start and the goal: every vertex of the start's
    # simplex is blocked.
    def fn(X):
        near = np.minimum(
            np.linalg.norm(X - [0.5, 0.0], axis=1),
            np.linalg.norm(X - np.array([-0.5, 0.0]), axis=1),
        )
        return np.where(near < 0.01, 1.0, -1.0)

    with pytest.raises(InputError, match="simplex containing the start"):
        grid_connectivity(
            fn,
            resolution=0.3,
            lower=-np.ones(d),
            upper=np.ones(d),
            start=[0.5, 0.0],
            goal=[-0.5, 0.0],
        )


def test_function_needs_box_and_ends():
    with pytest.raises(InputError, match="lower is required"):
        grid_connectivity(wall(), resolution=0.1)
    with pytest.raises(InputError, match="outside the joint limits"):
        grid_connectivity(wall(), 0.1, lower=[-1, -1], upper=[1, 1], start=[2, 0], goal=[0, 0.5])
    with pytest.raises(InputError, match="scenario"):
        grid_connectivity(42)
