"""Attribution: per traced component, its parities and obstacles; the separating set; culprits.

Without continuous joints a component separates start from goal iff the segment crosses it an
odd number of times. A separating component cut by a face of the joint-limit box is closed by
that limit: the face is a culprit too (``limit:<joint>:lower`` / ``upper``), since widening the
limit can open a path round the component.

With continuous joints (a torus in those coordinates) a *set* of components certifies iff (a)
none reaches a cut face and (b) its sum bounds: the segment crosses it an odd number of times
and every loop round a continuous coordinate an even number. The sum is over GF(2) (mod-2
chains), so finding such a set is linear algebra on bit vectors.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from nopath.certificate.parity import ParityWalks
from nopath.certificate.result import Component
from nopath.cspace.limits import limit_name
from nopath.cspace.problem import Problem
from nopath.triangulation.trace import TraceResult


@dataclass(frozen=True, eq=False)
class Attribution:
    """What the trace says about each component, and which of them separate."""

    components: list[Component]
    """Every traced component with its counts and obstacles."""
    separating: list[int]
    """Ids of the components whose sum separates start from goal ([] if none)."""
    odd: list[int]
    """Ids of the components the segment crosses an odd number of times."""
    culprit_weight: dict[str, int]
    """Obstacle name -> crossings recorded on the separating components."""
    unattributed: int
    """Segment parity seeds that own no traced crossing edge."""
    loops_unattributed: int
    """Loop parity seeds that own no traced crossing edge."""

    limit_culprits: tuple[str, ...] = ()
    """Joint-limit faces that close a separating component (``limit:<joint>:lower|upper``),
    in coordinate order."""
    inert_faces: tuple[str, ...] = ()
    """Inert joints (``Problem.inert``) whose limit faces a separating component reaches:
    not culprits (widening them cannot open a path), said in a note."""

    @property
    def culprits(self) -> list[str]:
        """Obstacles of the separating components, most crossings first, then the joint-limit
        faces that close them."""
        w = self.culprit_weight
        return sorted(w, key=lambda k: (-w[k], k)) + list(self.limit_culprits)


def attribute(prob: Problem, trace: TraceResult, walks: ParityWalks) -> Attribution:
    """Segment and loop crossings, cut faces and obstacles per component; the separating set."""
    K = len(trace.components)
    sc = np.asarray(trace.seed_component, dtype=np.int64)
    seg = sc[: walks.n_segment]
    counts = np.bincount(seg[seg >= 0], minlength=K)
    loops = []
    loops_unattr = 0
    for sl in walks.loop_slices:
        lc = sc[sl]
        loops_unattr += int(np.sum(lc < 0))
        loops.append(np.bincount(lc[lc >= 0], minlength=K))
    cut_bits = 0
    for i in np.flatnonzero(prob.periodic):
        cut_bits |= 3 << (2 * int(i))
    wraps = [bool(tc.faces & cut_bits) for tc in trace.components]
    # a component still being traced is not a surface yet: it separates nothing
    eligible = [not w and tc.complete for w, tc in zip(wraps, trace.components, strict=True)]
    vectors = []
    for tc in trace.components:
        v = int(counts[tc.id] % 2)
        for j, lcount in enumerate(loops):
            v |= int(lcount[tc.id] % 2) << (j + 1)
        vectors.append(v)
    separating = separating_set(vectors, [not e for e in eligible])
    sep = set(separating)
    limit_bits = 0
    comps = []
    weight: dict[str, int] = {}
    for tc in trace.components:
        comps.append(
            Component(
                id=int(tc.id),
                crossings=int(counts[tc.id]),
                separating=tc.id in sep,
                obstacles=_names_by_weight(prob, tc),
                limits=limit_faces(prob, tc.faces),
                edges=int(tc.edges),
                reaches_boundary=bool(tc.reaches_boundary),
                loop_crossings=[int(lc[tc.id]) for lc in loops],
                wraps=wraps[tc.id],
                complete=bool(tc.complete),
            )
        )
        if tc.id in sep:
            limit_bits |= int(tc.faces)
            for oid, n in zip(tc.obstacle_ids, tc.obstacle_counts, strict=True):
                nm = prob.name_of(int(oid))
                weight[nm] = weight.get(nm, 0) + int(n)
    return Attribution(
        components=comps,
        separating=separating,
        odd=[c for c in range(K) if counts[c] % 2 == 1],
        culprit_weight=weight,
        unattributed=int(np.sum(seg < 0)),
        loops_unattributed=loops_unattr,
        limit_culprits=tuple(limit_faces(prob, limit_bits)),
        inert_faces=tuple(prob.joint_names[i] for i in prob.inert if limit_bits >> (2 * i) & 3),
    )


def limit_faces(prob: Problem, faces: int) -> list[str]:
    """The joint-limit faces of a box-face bitmask (``TracedComponent.faces``), as culprit
    names in coordinate order. Cut faces of continuous coordinates are not limits, nor the
    faces of an inert coordinate (``Problem.inert``: widening a limit the obstacle region does
    not depend on cannot open a path)."""
    out = []
    names = prob.joint_names or tuple(f"q{i}" for i in range(prob.dim))
    for i in range(prob.dim):
        if prob.periodic[i] or i in prob.inert:
            continue
        for bit, side in ((2 * i, "lower"), (2 * i + 1, "upper")):
            if faces >> bit & 1:
                out.append(limit_name(names[i], side))
    return out


def _names_by_weight(prob: Problem, tc) -> list[str]:
    order = np.lexsort((np.asarray(tc.obstacle_ids), -np.asarray(tc.obstacle_counts)))
    names: list[str] = []
    for j in order:
        nm = prob.name_of(int(tc.obstacle_ids[j]))
        if nm not in names:
            names.append(nm)
    return names


def separating_set(vectors: list[int], wraps: list[bool]) -> list[int]:
    """Components whose sum separates start from goal, or [] (GF(2) linear algebra).

    ``vectors[c]`` has bit 0 = segment parity of component c and bit j = parity of loop j;
    components that ``wraps`` are not eligible. The target is bit 0 alone. Components that hit
    the target on their own are returned all together (without continuous joints: every odd
    component); otherwise one combination found by Gaussian elimination, if any.
    """
    eligible = [c for c, w in enumerate(wraps) if not w]
    alone = [c for c in eligible if vectors[c] == 1]
    if alone:
        return alone
    # Gaussian elimination over GF(2): pivot rows (value, combination as a set of components).
    basis: dict[int, tuple[int, frozenset[int]]] = {}
    for c in eligible:
        v, combo = vectors[c], frozenset([c])
        while v:
            top = v.bit_length() - 1
            if top not in basis:
                basis[top] = (v, combo)
                break
            bv, bc = basis[top]
            v ^= bv
            combo = combo ^ bc
    v, combo = 1, frozenset()
    while v:
        top = v.bit_length() - 1
        if top not in basis:
            return []
        bv, bc = basis[top]
        v ^= bv
        combo = combo ^ bc
    return sorted(combo)
