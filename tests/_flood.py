"""A grid oracle for 2-D configuration spaces, written in the tests (nothing from nopath):
shared by the test modules that check verdicts and proofs against it."""

from __future__ import annotations

import itertools
from collections import deque

import numpy as np


def flood(clear, lower, upper, start, goal, lip, n=(161, 161), periodic=(False, False)):
    """``"disconnected"`` (every path from start to goal meets a grid cell certainly in
    collision), ``"connected"`` (a 4-connected chain of cells certainly free joins them) or
    None (undecided). ``clear(Q (N, 2)) -> (N,)`` changes at most ``lip`` per unit of
    (Euclidean) joint motion: a cell of half-diagonal r is certainly colliding when
    clear(centre) < -lip r, certainly free when clear(centre) > lip r. Cells are centred on
    the grid nodes, ``n`` per axis, the last node of a periodic axis being the first."""
    axes = [np.linspace(lo, hi, k) for lo, hi, k in zip(lower, upper, n, strict=True)]
    h = np.array([a[1] - a[0] for a in axes])
    G = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 2)
    v = clear(G).reshape(n)
    r = lip * 0.5 * float(np.linalg.norm(h))

    def node(q):
        return tuple(
            round(float((q[i] - lower[i]) / h[i])) % (n[i] - 1 if periodic[i] else 10**9)
            for i in range(2)
        )

    def joined(ok):
        s, g = node(start), node(goal)
        if not (ok[s] and ok[g]):
            return False
        seen = np.zeros(n, bool)
        seen[s] = True
        todo = deque([s])
        while todo:
            c = todo.popleft()
            if c == g:
                return True
            for dim, step in itertools.product(range(2), (-1, 1)):
                nb = list(c)
                nb[dim] += step
                if periodic[dim]:
                    nb[dim] %= n[dim] - 1
                if not 0 <= nb[dim] < n[dim]:
                    continue
                nb = tuple(nb)
                if ok[nb] and not seen[nb]:
                    seen[nb] = True
                    todo.append(nb)
        return False

    if not joined(v >= -r):  # cells not certainly in collision
        return "disconnected"
    if joined(v > r):
        return "connected"
    return None
