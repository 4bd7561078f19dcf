"""What a removal leaves of a certificate's separation, decided without tracing again.

:func:`capture` certifies a problem with the trace streamed and keeps, for the separating
components, which obstacle gives the signed distance at each vertex of their crossing edges
(``fn``'s ids: the nearest obstacle) and which box faces they reach (:class:`Separation`).

Why a component the removal does not touch is found again, the same, by a new trace of the
reduced problem (so the removal is ``not_sufficient`` at the certificate's resolution without
tracing; the argument of the trace cache, ``nopath.batch.cache``):

* Removing obstacles only drops terms of the minimum, so at a vertex whose value came from an
  obstacle that stays, the reduced value is the same number (``SignedDistance.without`` masks
  pairs; the values are equal bit for bit, tested).
* Every vertex of a simplex with a crossing edge is an endpoint of one (its other vertices
  include one of the opposite sign), and every triangle on a crossing edge has its third vertex
  on a crossing edge of the same component. So if no vertex of a component's crossing edges
  takes its value from a removed obstacle, every sign the component's adjacency reads is the
  same: the same edges, the same triangles, no new edge joining it. It stays a whole component,
  crossed by the same parity walks as often (a walk's simplex lies on it iff it holds one of its
  edges), so it still separates.
* Widening a joint limit grows the box. A component that reaches none of the widened faces has
  every triangle of its edges inside the old box, hence the new one, and the faces it reaches
  are still faces of the new box: again the same component.

Anything else (a removed obstacle giving the value at one vertex, or a widened face the
component reaches) goes to a new trace. The crossing points per obstacle are kept as well:
they are where a removed obstacle's surface was, the hints of the guided witness search.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from nopath.certificate import Certificate, CertifyConfig, certify_problem
from nopath.cspace.limits import parse_limit
from nopath.cspace.problem import Problem
from nopath.triangulation.lattice import LatticeBox
from nopath.triangulation.trace import trace_components

#: Vertices evaluated per call of ``fn`` (bounds the temporaries).
_CHUNK = 200_000


class RecordingTracer:
    """A drop-in tracer (``certify_problem(tracer=...)``) that streams the trace and keeps the
    last call's ``fn``, lattice, box and result."""

    def __init__(self) -> None:
        self.call: tuple | None = None

    def __call__(self, fn, lattice, lower, upper, seeds, config):
        res = trace_components(
            fn, lattice, lower, upper, seeds, dataclasses.replace(config, stream=True)
        )
        self.call = (fn, lattice, np.asarray(lower), np.asarray(upper), res)
        return res


@dataclass(frozen=True, eq=False)
class _Group:
    """Separating components that separate together, and what their vertices depend on."""

    components: tuple[int, ...]
    """Component ids."""
    edges: int
    """Crossing edges on them."""
    vertices: int
    """Distinct vertices of those edges, each evaluated once."""
    vertex_obstacles: frozenset[str]
    """Names of the obstacles (and self-collision pairs) giving ``fn`` at some vertex."""
    faces: int
    """Box faces they reach (``TracedComponent.faces`` bits, OR-ed)."""


@dataclass(frozen=True, eq=False)
class Separation:
    """The separating components of a streamed trace, as a removal can leave them."""

    groups: tuple[_Group, ...]
    """Sets of separating components each of which separates on its own: every separating
    component alone, or with continuous joints the whole separating set (a sum)."""
    joint_names: tuple[str, ...]
    """Coordinate names (for the faces' names)."""
    points: np.ndarray
    """(E, d) every crossing point of the trace."""
    point_obstacle: np.ndarray
    """(E,) obstacle id at each crossing point."""
    names: tuple[str, ...]
    """Obstacle name per id."""

    def untouched(self, removed: tuple[str, ...]) -> _Group | None:
        """A group of separating components that removing ``removed`` (obstacle names and
        ``limit:<joint>:lower|upper`` faces) leaves as it is (module docstring), or None."""
        return next((g for g in self.groups if self._keeps(g, removed)), None)

    def _keeps(self, group: _Group, removed: tuple[str, ...]) -> bool:
        for name in removed:
            lim = parse_limit(name)
            if lim is None:
                if name in group.vertex_obstacles:
                    return False
                continue
            joint, side = lim
            if joint not in self.joint_names:
                return False
            bit = 2 * self.joint_names.index(joint) + (side == "upper")
            if group.faces >> bit & 1:
                return False
        return True

    def hints(self, removed: tuple[str, ...], count: int, seed: int) -> np.ndarray:
        """(K, d) at most ``count`` crossing points that lay on the removed obstacles' surfaces
        (a seeded sample): where the removal opens space."""
        ids = [self.names.index(n) for n in removed if n in self.names]
        pts = self.points[np.isin(self.point_obstacle, ids)]
        if len(pts) > count:
            rng = np.random.default_rng(seed)
            pts = pts[np.sort(rng.choice(len(pts), count, replace=False))]
        return pts


def capture(
    prob: Problem, resolution: float | None, seed: int, config: CertifyConfig
) -> tuple[Certificate, Separation | None]:
    """Certify ``prob`` (``config``, the trace streamed) and record its separation; None when
    the verdict is not a traced separation."""
    rec = RecordingTracer()
    cert = certify_problem(prob, resolution, seed=seed, config=config, tracer=rec)
    sep_ids = tuple(c.id for c in cert.components if c.separating)
    if cert.verdict != "infeasible" or rec.call is None or not sep_ids:
        return cert, None
    fn, lattice, lower, upper, res = rec.call
    box = LatticeBox.create(lattice, lower, upper)
    together = [sep_ids] if np.any(prob.periodic) else [(c,) for c in sep_ids]
    groups = tuple(_group(prob, fn, lattice, box, res, ids) for ids in together)
    names = tuple(prob.name_of(i) for i in range(max(len(prob.names), 1)))
    return cert, Separation(
        groups=groups,
        joint_names=tuple(prob.joint_names),
        points=res.points,
        point_obstacle=res.point_obstacle,
        names=names,
    )


def _group(prob: Problem, fn, lattice, box: LatticeBox, res, ids: tuple[int, ...]) -> _Group:
    """The vertices of components ``ids``, evaluated once, and the faces they reach."""
    mask = np.isin(res.edge_component, ids)
    a, b = box.edge_endpoints(res.edge_keys[mask])
    keys = np.unique(np.concatenate([box.pack_vertices(a), box.pack_vertices(b)]))
    seen: set[int] = set()
    for lo in range(0, len(keys), _CHUNK):
        X = lattice.to_cartesian(box.unpack_vertices(keys[lo : lo + _CHUNK]))
        _, vid = fn(X)
        seen.update(int(i) for i in np.unique(vid))
    faces = 0
    for tc in res.components:
        if tc.id in ids:
            faces |= int(tc.faces)
    return _Group(
        components=tuple(ids),
        edges=int(mask.sum()),
        vertices=len(keys),
        vertex_obstacles=frozenset(prob.name_of(i) for i in seen if i >= 0),
        faces=faces,
    )
