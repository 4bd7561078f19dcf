"""The Coxeter Ã_d lattice: coordinates, point location, canonical edge keys and triangle tables.

Conventions: ``docs/architecture.md`` §3. Vertices are ``y ∈ Z^d`` and the Cartesian point is
``x = λ·M·y + b`` with ``M`` upper triangular and ``Mᵀ M = 2·(I − J/(d+1))`` (GUDHI's
normalisation). In lattice coordinates the triangulation is the Freudenthal–Kuhn triangulation
of the unit cubes of ``Z^d``; ``M`` maps it onto the Coxeter triangulation of type Ã_d.

An edge is ``(u, S)``: base vertex ``u`` (the componentwise minimum endpoint) and a nonempty
bitmask ``S ⊆ {0..d−1}``; its endpoints are ``u`` and ``u + 1_S``. Inside a :class:`LatticeBox`
an edge is packed into one non-negative int64 as ``(vertex_key(u) << d) | S``.

Sign rule (``docs/architecture.md`` §3): a vertex is *inside* iff ``f(v) <= 0``; an edge crosses
iff its two endpoints differ. :func:`crosses` is the one place that rule is written down.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from nopath.errors import InputError

#: Largest dimension the lattice supports (edge keys, d mask bits plus the coordinate fields,
#: must fit in the 62 usable bits of an int64; a box that needs more is an InputError).
MAX_DIM = 7

#: Bits available for an edge key: 63 minus one so every key is non-negative and ``-1`` is free
#: as an "empty" marker in hash tables.
_KEY_BITS = 62


def coxeter_matrix(dim: int) -> np.ndarray:
    """Unscaled Ã_d matrix ``M`` (d, d): upper triangular with ``Mᵀ M = 2·(I − J/(d+1))``.

    ``M = Cᵀ`` where ``C`` is the (lower) Cholesky factor of the Gram matrix; for ``d = 1`` it
    is ``[[1]]``, the plain grid.
    """
    _check_dim(dim)
    gram = 2.0 * (np.eye(dim) - np.full((dim, dim), 1.0 / (dim + 1)))
    return np.ascontiguousarray(np.linalg.cholesky(gram).T)


def crosses(values_a: np.ndarray, values_b: np.ndarray) -> np.ndarray:
    """Sign rule: ``True`` where an edge with endpoint values ``values_a``, ``values_b`` crosses.

    A vertex is inside iff ``f <= 0`` (an exact zero is inside); NaN counts as outside.
    """
    return (np.asarray(values_a) <= 0) != (np.asarray(values_b) <= 0)


def _check_dim(dim: int) -> None:
    if isinstance(dim, bool) or not isinstance(dim, int | np.integer) or not 1 <= dim <= MAX_DIM:
        raise InputError(f"dim must be an integer in 1..{MAX_DIM}, got {dim!r}")


def _as_2d(a, d: int, name: str, dtype=np.float64) -> np.ndarray:
    arr = np.asarray(a, dtype=dtype)
    if arr.ndim != 2 or arr.shape[1] != d:
        raise InputError(f"{name} must have shape (N, {d}), got {np.shape(a)}")
    return arr


@dataclass(frozen=True, eq=False)
class Lattice:
    """A scaled, offset Coxeter Ã_d lattice ``x = λ·M·y + b``."""

    dim: int
    """Dimension ``d`` (1..7; tracing needs 2..7)."""
    resolution: float
    """Scale ``λ > 0`` (the user's resolution); edge lengths are ``λ·sqrt(2m(d+1−m)/(d+1))``."""
    offset: np.ndarray
    """(d,) float64 offset ``b``; read-only."""
    matrix: np.ndarray = field(init=False, repr=False)
    """(d, d) float64 unscaled ``M`` (upper triangular, ``Mᵀ M = 2(I − J/(d+1))``); read-only."""
    matrix_inv: np.ndarray = field(init=False, repr=False)
    """(d, d) float64 ``M⁻¹`` (upper triangular); read-only."""

    def __post_init__(self) -> None:
        _check_dim(self.dim)
        res = float(self.resolution)
        if not (math.isfinite(res) and res > 0):
            raise InputError(f"resolution must be a finite number > 0, got {self.resolution!r}")
        off = np.array(self.offset, dtype=np.float64).reshape(-1)
        if off.shape != (self.dim,) or not np.all(np.isfinite(off)):
            raise InputError(f"offset must be {self.dim} finite numbers, got {self.offset!r}")
        off.setflags(write=False)
        mat = coxeter_matrix(int(self.dim))
        mat.setflags(write=False)
        inv = np.linalg.inv(mat)
        inv.setflags(write=False)
        object.__setattr__(self, "dim", int(self.dim))
        object.__setattr__(self, "resolution", res)
        object.__setattr__(self, "offset", off)
        object.__setattr__(self, "matrix", mat)
        object.__setattr__(self, "matrix_inv", inv)

    @classmethod
    def create(cls, dim: int, resolution: float, seed: int | None = 0, offset=None) -> Lattice:
        """Lattice with an explicit ``offset``, or one drawn from ``seed``.

        An explicit ``offset`` wins. Otherwise, with ``seed`` not None, ``b = λ·M·r`` with ``r``
        uniform in ``[0, 1)^d`` from ``np.random.default_rng(seed)`` (a uniform point of one
        lattice cell, so axis-aligned geometry rarely hits a vertex exactly); ``seed=None``
        gives the zero offset.
        """
        _check_dim(dim)
        if offset is None:
            if seed is None:
                offset = np.zeros(dim)
            else:
                r = np.random.default_rng(seed).random(dim)
                offset = float(resolution) * (coxeter_matrix(dim) @ r)
        return cls(dim=dim, resolution=resolution, offset=offset)

    @property
    def circumradius(self) -> float:
        """Circumradius of every simplex: ``λ·sqrt(d(d+2)/(6(d+1)))``."""
        d = self.dim
        return self.resolution * math.sqrt(d * (d + 2) / (6.0 * (d + 1)))

    def edge_length(self, size: int) -> float:
        """Length of an edge whose mask has ``size`` bits: ``λ·sqrt(2m(d+1−m)/(d+1))``."""
        d = self.dim
        if not 1 <= size <= d:
            raise InputError(f"edge mask size must be in 1..{d}, got {size!r}")
        return self.resolution * math.sqrt(2.0 * size * (d + 1 - size) / (d + 1))

    def to_cartesian(self, Y: np.ndarray) -> np.ndarray:
        """(N, d) lattice coordinates (int or float) -> (N, d) float64 Cartesian points.

        The arithmetic order is fixed (``acc_i += M[i, j]·y_j`` for ``j = 0..d−1``, then
        ``acc·λ + b``) so that the tracer's compiled kernels reproduce the same floats bit for
        bit: a vertex's box membership and its ``fn`` value never depend on the code path.
        """
        Y = _as_2d(Y, self.dim, "Y")
        acc = np.zeros(Y.shape, dtype=np.float64)
        for j in range(self.dim):
            acc += Y[:, j : j + 1] * self.matrix[:, j]
        return acc * self.resolution + self.offset

    def to_lattice(self, X: np.ndarray) -> np.ndarray:
        """(N, d) Cartesian points -> (N, d) float64 lattice coordinates ``M⁻¹(x − b)/λ``.

        Bit-stable: each row is computed by the same elementwise operations in the same order
        whatever N is (a BLAS product may block a batch differently from a single row and
        round the last bit otherwise), so :meth:`locate` gives a point the same simplex alone
        and in any batch."""
        X = _as_2d(X, self.dim, "X")
        Z = (X - self.offset) / self.resolution
        Minv = self.matrix_inv
        Y = np.zeros_like(Z)
        for j in range(self.dim):  # Y[:, i] = sum_j Minv[i, j] Z[:, j], j in order
            Y += Z[:, j : j + 1] * Minv[:, j][None, :]
        return Y

    def locate(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Simplex containing each point: ``(base, order)``, both (N, d) int64.

        The vertices are ``v0 = base`` and ``v_k = v_{k−1} + e_{order[k−1]}`` (k = 1..d): the
        Freudenthal–Kuhn simplex of the cube ``base + [0, 1]^d`` whose coordinates' fractional
        parts are sorted decreasingly along ``order``. Points on a shared face (ties) get one of
        the simplices containing them, deterministically (stable sort).
        """
        Yf = self.to_lattice(X)
        base = np.floor(Yf)
        frac = Yf - base
        order = np.argsort(-frac, axis=1, kind="stable").astype(np.int64)
        return base.astype(np.int64), order

    def simplex_vertices(self, base: np.ndarray, order: np.ndarray) -> np.ndarray:
        """(N, d+1, d) int64 vertices of the simplices ``(base, order)`` from :meth:`locate`."""
        d = self.dim
        base = _as_2d(base, d, "base", np.int64)
        order = _as_2d(order, d, "order", np.int64)
        if base.shape != order.shape:
            raise InputError(f"base {base.shape} and order {order.shape} differ in shape")
        steps = np.zeros((base.shape[0], d + 1, d), dtype=np.int64)
        rows = np.arange(base.shape[0])[:, None]
        steps[rows, np.arange(1, d + 1)[None, :], order] = 1
        return base[:, None, :] + np.cumsum(steps, axis=1)


def simplex_edges(order: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Edges of located simplices as (vertex index in the simplex, mask).

    For each of the ``d(d+1)/2`` pairs ``i < j`` of simplex vertices, the edge has base
    ``v_i`` and mask ``{order[i], …, order[j−1]}``. Returns ``first`` (P,) int64 (the vertex
    index i, shared by all rows) and ``masks`` (N, P) int64.
    """
    order = np.asarray(order, dtype=np.int64)
    n, d = order.shape
    pairs = [(i, j) for i in range(d + 1) for j in range(i + 1, d + 1)]
    bits = np.left_shift(np.int64(1), order)  # (N, d)
    cum = np.zeros((n, d + 1), dtype=np.int64)
    cum[:, 1:] = np.cumsum(bits, axis=1)  # bits are distinct, so the sum is the OR
    first = np.array([i for i, _ in pairs], dtype=np.int64)
    masks = np.stack([cum[:, j] - cum[:, i] for i, j in pairs], axis=1)
    return first, masks


def mask_vector(masks: np.ndarray, dim: int) -> np.ndarray:
    """(N,) bitmasks -> (N, d) int64 0/1 indicator vectors ``1_S``."""
    masks = np.asarray(masks, dtype=np.int64)
    return (masks[:, None] >> np.arange(dim, dtype=np.int64)) & 1


@dataclass(frozen=True, eq=False)
class LatticeBox:
    """The lattice restricted to a joint-limit box, with the int64 key packing.

    Domain rule: a vertex is in the box iff its Cartesian point (:meth:`Lattice.to_cartesian`)
    lies in the closed box ``[lower, upper]``; an edge is in the domain iff both endpoints are.
    Vertex keys pack ``y − origin`` with ``bits[i]`` bits per axis at ``shifts[i]``; edge keys
    are ``(vertex_key(u) << d) | S``.
    """

    lattice: Lattice
    """The lattice."""
    lower: np.ndarray
    """(d,) float64 lower joint limits."""
    upper: np.ndarray
    """(d,) float64 upper joint limits."""
    origin: np.ndarray
    """(d,) int64 smallest lattice coordinate per axis any in-box vertex can have (with margin)."""
    extent: np.ndarray
    """(d,) int64 number of lattice coordinate values per axis covered by the packing."""
    bits: np.ndarray
    """(d,) int64 bits per axis in a vertex key."""
    shifts: np.ndarray
    """(d,) int64 bit offset of each axis in a vertex key."""

    @classmethod
    def create(cls, lattice: Lattice, lower, upper) -> LatticeBox:
        """Box ``[lower, upper]``; raises InputError when its edge keys do not fit an int64."""
        d = lattice.dim
        lo = np.array(lower, dtype=np.float64).reshape(-1)
        hi = np.array(upper, dtype=np.float64).reshape(-1)
        if lo.shape != (d,) or hi.shape != (d,):
            raise InputError(f"lower and upper must have {d} entries, got {lower!r}, {upper!r}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi)) and np.all(lo < hi)):
            raise InputError(f"box needs finite lower < upper per axis, got {lo}, {hi}")
        ymin, extent_f = _packing_range(lattice.matrix_inv, lattice.offset, lattice.resolution,
                                        lo, hi)  # fmt: skip
        if not np.all(extent_f < 2.0**_KEY_BITS):
            raise InputError(_too_big_message(lattice, lo, hi, None))
        origin = ymin.astype(np.int64)
        extent = extent_f.astype(np.int64)
        bits = _axis_bits(extent)
        if int(bits.sum()) + d > _KEY_BITS:
            raise InputError(_too_big_message(lattice, lo, hi, int(bits.sum()) + d))
        shifts = np.concatenate([[0], np.cumsum(bits)[:-1]]).astype(np.int64)
        for arr in (lo, hi, origin, extent, bits, shifts):
            arr.setflags(write=False)
        return cls(lattice, lo, hi, origin, extent, bits, shifts)

    @property
    def dim(self) -> int:
        """Dimension ``d``."""
        return self.lattice.dim

    def contains(self, Y: np.ndarray) -> np.ndarray:
        """(N,) bool: vertices ``Y`` (N, d) whose Cartesian point lies in the closed box."""
        X = self.lattice.to_cartesian(Y)
        return np.all((X >= self.lower) & (X <= self.upper), axis=1)

    def pack_vertices(self, Y: np.ndarray) -> np.ndarray:
        """(N, d) int vertices inside the packing range -> (N,) int64 vertex keys."""
        Y = _as_2d(Y, self.dim, "Y", np.int64)
        rel = Y - self.origin
        if np.any(rel < 0) or np.any(rel >= self.extent):
            raise InputError("vertex outside the box's packing range")
        return np.sum(rel << self.shifts, axis=1, dtype=np.int64)

    def unpack_vertices(self, keys: np.ndarray) -> np.ndarray:
        """(N,) int64 vertex keys -> (N, d) int64 vertices."""
        keys = np.asarray(keys, dtype=np.int64).reshape(-1, 1)
        return ((keys >> self.shifts) & ((np.int64(1) << self.bits) - 1)) + self.origin

    def pack_edges(self, base: np.ndarray, masks: np.ndarray) -> np.ndarray:
        """Base vertices (N, d) and masks (N,) -> (N,) int64 canonical edge keys."""
        masks = np.asarray(masks, dtype=np.int64).reshape(-1)
        if np.any(masks <= 0) or np.any(masks >= (1 << self.dim)):
            raise InputError(f"edge masks must be in 1..{(1 << self.dim) - 1}")
        return (self.pack_vertices(base) << self.dim) | masks

    def unpack_edges(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) int64 edge keys -> base vertices (N, d) int64 and masks (N,) int64."""
        keys = np.asarray(keys, dtype=np.int64).reshape(-1)
        masks = keys & ((1 << self.dim) - 1)
        return self.unpack_vertices(keys >> self.dim), masks

    def edge_endpoints(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) edge keys -> endpoints ``u`` and ``u + 1_S``, each (N, d) int64."""
        base, masks = self.unpack_edges(keys)
        return base, base + mask_vector(masks, self.dim)

    def neighbour_edges(self, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Batched triangle neighbours of edges (NumPy reference of the tracer's kernel).

        For every triangle through each edge whose third vertex is in the box, both other edges
        of the triangle. Returns ``source`` (P,) int64 (row of ``keys``) and ``neighbours``
        (P, 2) int64 edge keys (column 0: the edge through ``u``; column 1: through ``u + 1_S``).
        """
        table = triangle_table(self.dim)
        base, masks = self.unpack_edges(keys)
        counts = table.start[masks + 1] - table.start[masks]
        source = np.repeat(np.arange(len(masks), dtype=np.int64), counts)
        first = np.repeat(table.start[masks] - np.cumsum(counts) + counts, counts)
        tri = first + np.arange(len(source), dtype=np.int64)
        u = base[source]
        keep = self.contains(u + table.w_offset[tri])
        source, tri, u = source[keep], tri[keep], u[keep]
        near = self.pack_edges(u + table.near_offset[tri], table.near_mask[tri])
        far = self.pack_edges(u + table.far_offset[tri], table.far_mask[tri])
        return source, np.stack([near, far], axis=1)


def _packing_range(minv, offset, lam, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """(ymin, extent) per axis of the lattice coordinates an in-box vertex can have.

    The box in lattice coordinates is a parallelepiped; bound it per axis, plus a margin of one
    so rounding never puts an in-box vertex outside the packing.
    """
    mid = (lo + hi) / 2.0
    half = (hi - lo) / 2.0
    centre = minv @ ((mid - offset) / lam)
    radius = np.abs(minv) @ (half / lam)
    ymin = np.floor(centre - radius) - 1
    ymax = np.ceil(centre + radius) + 1
    return ymin, ymax - ymin + 1


def _axis_bits(extent) -> np.ndarray:
    return np.array([max(1, int(e - 1).bit_length()) for e in extent], dtype=np.int64)


def _too_big_message(lattice: Lattice, lo, hi, needed: int | None) -> str:
    d = lattice.dim
    need = f" needs {needed} bits ({d} mask bits + coordinates)," if needed is not None else ""
    # the finest resolution (in steps of 2^(1/8)) whose packing fits, offset scaled alike
    fits = None
    lam = lattice.resolution
    for k in range(1, 8 * 64):
        f = 2.0 ** (k / 8.0)
        _, ext = _packing_range(lattice.matrix_inv, lattice.offset * f, lam * f, lo, hi)
        if np.all(ext < 2.0**_KEY_BITS) and int(_axis_bits(ext).sum()) + d <= _KEY_BITS:
            fits = lam * f
            break
    hint = f" (about {fits:.3g} or coarser fits)" if fits is not None else ""
    return (
        f"box [{lo.tolist()}, {hi.tolist()}] at resolution {lam:g} in d={d}{need} more than "
        f"the {_KEY_BITS} bits of an int64 edge key; use a coarser resolution{hint} or a "
        "smaller box"
    )


@dataclass(frozen=True, eq=False)
class TriangleTable:
    """Per-d triangle offset tables: the triangles through each edge type (``docs/architecture.md``
    §3).

    Triangles through edges of mask ``S`` are rows ``start[S]:start[S+1]``; the third vertex is
    ``w = u + w_offset``; the triangle's other edges are ``(u + near_offset, near_mask)``
    (through ``u`` and ``w``) and ``(u + far_offset, far_mask)`` (through ``u + 1_S`` and ``w``).
    """

    dim: int
    """Dimension ``d``."""
    start: np.ndarray
    """(2^d + 1,) int64 row ranges per mask (mask 0 is empty)."""
    w_offset: np.ndarray
    """(T, d) int64 third vertex relative to the edge's base."""
    near_offset: np.ndarray
    """(T, d) int64 base of the edge through ``u`` and ``w``, relative to ``u``."""
    near_mask: np.ndarray
    """(T,) int64 mask of that edge."""
    far_offset: np.ndarray
    """(T, d) int64 base of the edge through ``u + 1_S`` and ``w``, relative to ``u``."""
    far_mask: np.ndarray
    """(T,) int64 mask of that edge."""


def triangle_count(dim: int, size: int) -> int:
    """Triangles through an edge whose mask has ``size`` bits: ``2^m + 2^(d+1−m) − 4``."""
    return 2**size + 2 ** (dim + 1 - size) - 4


@functools.cache
def triangle_table(dim: int) -> TriangleTable:
    """The :class:`TriangleTable` for dimension ``dim`` (computed once, read-only)."""
    _check_dim(dim)
    full = (1 << dim) - 1

    def vec(mask: int) -> list[int]:
        return [(mask >> i) & 1 for i in range(dim)]

    def subsets(mask: int):
        # nonempty submasks of mask, in increasing order
        return [a for a in range(1, mask + 1) if a & mask == a]

    start = [0, 0]
    w_off, near_off, near_mask, far_off, far_mask = [], [], [], [], []
    zero = [0] * dim
    for s in range(1, full + 1):
        comp = full & ~s
        # (a) w = u + 1_A, ∅ ≠ A ⊊ S: edges (u, A) and (u + 1_A, S \ A)
        for a in subsets(s):
            if a != s:
                w_off.append(vec(a))
                near_off.append(zero)
                near_mask.append(a)
                far_off.append(vec(a))
                far_mask.append(s & ~a)
        # (b) w = u + 1_S + 1_B, ∅ ≠ B ⊆ Sᶜ: edges (u, S ∪ B) and (u + 1_S, B)
        for b in subsets(comp):
            w_off.append(vec(s | b))
            near_off.append(zero)
            near_mask.append(s | b)
            far_off.append(vec(s))
            far_mask.append(b)
        # (c) w = u − 1_B, ∅ ≠ B ⊆ Sᶜ: edges (u − 1_B, B) and (u − 1_B, S ∪ B)
        for b in subsets(comp):
            neg = [-x for x in vec(b)]
            w_off.append(neg)
            near_off.append(neg)
            near_mask.append(b)
            far_off.append(neg)
            far_mask.append(s | b)
        start.append(len(w_off))

    def arr(rows, shape1=None):
        a = np.array(rows, dtype=np.int64)
        if shape1 is not None:
            a = a.reshape(-1, shape1)
        a.setflags(write=False)
        return a

    return TriangleTable(
        dim=dim,
        start=arr(start),
        w_offset=arr(w_off, dim),
        near_offset=arr(near_off, dim),
        near_mask=arr(near_mask),
        far_offset=arr(far_off, dim),
        far_mask=arr(far_mask),
    )
