"""What the 3-D views draw, as plain arrays: :func:`build_view` and its :class:`ViewData`.

Both views (the live viser view, :mod:`nopath.viz.live`, and the self-contained HTML report,
:mod:`nopath.viz.report_html`) draw the same data, built here from a scenario, its certificate
and, optionally, an explanation:

* the robot from its own collision model (every primitive and mesh hull the signed distance
  uses, as triangles in the solid's frame), with the world pose of every solid at every frame
  of each motion;
* every obstacle (triangles in the world frame; a half-space as a square patch of its plane),
  its role (culprit or other) and its name;
* the motions: the witness path of a feasible answer, the verified path of each sufficient
  removal set, or the straight start → goal motion (which collides) when there is no path;
* the removal sets of :func:`nopath.explain`, sufficient or not;
* the traced boundary as points in C-space (subsampled), each with the obstacle recorded at it
  and whether it lies on a separating component.

Nothing here does I/O or needs an optional package, except hulls (scipy, installed with the
``mesh`` extra that reads meshes).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from nopath.certificate.summary import summary_rows
from nopath.cspace.limits import is_limit
from nopath.errors import InputError
from nopath.evidence.paths import resample_path
from nopath.model.kinds import BY_CODE

#: Colours (RGB, 0..1) shared by the views.
ROBOT_RGB = (0.16, 0.42, 0.78)
CULPRIT_RGB = (0.86, 0.16, 0.16)
OBSTACLE_RGB = (0.55, 0.56, 0.6)
#: Opacity of the robot drawn at its goal.
GHOST_OPACITY = 0.3
#: Colours of the obstacles recorded at boundary points (cycled; tab10-like).
PALETTE = (
    (0.12, 0.47, 0.71),
    (1.00, 0.50, 0.05),
    (0.17, 0.63, 0.17),
    (0.84, 0.15, 0.16),
    (0.58, 0.40, 0.74),
    (0.55, 0.34, 0.29),
    (0.89, 0.47, 0.76),
    (0.50, 0.50, 0.50),
    (0.74, 0.74, 0.13),
    (0.09, 0.75, 0.81),
)
#: Colour of boundary points that lie on no separating component.
OTHER_POINT_RGB = (0.80, 0.80, 0.80)

#: What a removal set's status means, in words.
STATUS_WORDS = {
    "sufficient": "removing it opens a path (verified)",
    "not_sufficient": "not enough: still infeasible",
    "undecided": "undecided: the budget ran out",
    "changed": "the smallest change found opens a path (verified)",
}

#: Colour of an obstacle drawn where ``nopath explain --how-much`` moved or shrank it.
CHANGED_RGB = (0.18, 0.62, 0.33)


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh."""

    vertices: np.ndarray
    """(n, 3) float64 positions."""
    triangles: np.ndarray
    """(m, 3) int32 vertex indices."""


@dataclass(frozen=True)
class Solid:
    """One drawn solid: a robot primitive (mesh in its own frame, posed per frame) or an
    obstacle (mesh in the world frame)."""

    name: str
    """Obstacle name, or ``link/kind#i`` for a robot solid."""
    mesh: Mesh
    role: str
    """``"robot"``, ``"culprit"``, ``"obstacle"`` or ``"changed"`` (an obstacle where a
    how-much change puts it, drawn only while that change is selected)."""
    kind: str
    """Primitive kind name (``"box"``, ``"convex"``, ...)."""


@dataclass(frozen=True)
class Motion:
    """A motion the views animate."""

    label: str
    """What it is, in words."""
    source: str
    """``"witness"``, ``"removal"``, ``"change"`` (a how-much change's path) or ``"segment"``
    (the straight start → goal motion)."""
    configs: np.ndarray
    """(F, d) configurations, evenly spaced along the path."""
    poses: np.ndarray
    """(F, P, 4, 4) world pose of every robot solid (:attr:`ViewData.robot`) at every frame."""
    collides: bool
    """True for the straight motion of an answer without a path (it is not collision-free)."""


@dataclass(frozen=True)
class RemovalSet:
    """One removal set of :func:`nopath.explain` and what removing it does."""

    removed: tuple[str, ...]
    status: str
    """``"sufficient"``, ``"not_sufficient"`` or ``"undecided"``."""
    motion: int
    """Index into :attr:`ViewData.motions` of its verified path, or -1 (no path)."""
    shown: tuple[str, ...] = ()
    """Names of ``"changed"`` obstacles (role ``"changed"``) drawn only while it is selected:
    a how-much change draws its obstacle where the change puts it."""
    label: str = ""
    """What it does in words, when not a removal (a change: "move 22 cm along +y")."""

    @property
    def words(self) -> str:
        return self.label or STATUS_WORDS.get(self.status, self.status)

    @property
    def action(self) -> str:
        """The toggle's verb and object: ``hide frame_top`` or ``change frame_top``."""
        verb = "change" if self.status == "changed" else "hide"
        return f"{verb} {' + '.join(self.removed)}"


@dataclass(frozen=True)
class Boundary:
    """The traced boundary, as points in C-space."""

    points: np.ndarray
    """(n, d) float64 crossing points drawn (a subsample of :attr:`total`)."""
    obstacle: np.ndarray
    """(n,) int64 index into :attr:`names` of the obstacle recorded at each point (-1: none)."""
    separating: np.ndarray
    """(n,) bool: the point lies on a separating component."""
    names: tuple[str, ...]
    """Obstacle names (then self-collision pairs), as the signed distance numbers them."""
    total: int
    """Crossing points traced."""
    joints: tuple[int, int, int]
    """The three joints shown first (those along which the separating points spread most)."""


@dataclass(frozen=True)
class ViewData:
    """Everything a 3-D view of one answer draws (:func:`build_view`)."""

    problem: str
    verdict: str
    culprits: tuple[str, ...]
    robot: tuple[Solid, ...]
    """Robot solids, meshes in each solid's own frame."""
    start_poses: np.ndarray
    """(P, 4, 4) world poses of the robot solids at the start."""
    goal_poses: np.ndarray
    """(P, 4, 4) at the goal."""
    obstacles: tuple[Solid, ...]
    """Obstacles, meshes in the world frame, scene order."""
    motions: tuple[Motion, ...]
    """Motion 0 is the one shown first (witness path, or the straight motion)."""
    removals: tuple[RemovalSet, ...]
    joint_names: tuple[str, ...]
    lower: np.ndarray
    """(d,) joint-limit box (the C-space view's axes)."""
    upper: np.ndarray
    start: np.ndarray
    """(d,) start configuration."""
    goal: np.ndarray
    boundary: Boundary | None
    """None when no trace with points was given."""
    panel: dict
    """Verdict, resolution, guarantees and timings, as text (label -> value), in order."""
    text: str = ""
    """The certificate as the CLI prints it (may be empty)."""
    proven: bool = False
    """A resolution-free proof holds (the certificate's ``proof.proven``)."""
    bounds: np.ndarray = field(default_factory=lambda: np.zeros((2, 3)))
    """(2, 3) lower and upper corner of everything drawn (obstacles and the robot at every
    frame; half-spaces excluded)."""


# ------------------------------------------------------------------------------- meshes


def _fan(polygons: list[np.ndarray]) -> Mesh:
    """Triangles of convex polygons (each (k, 3)), fanned from their first corner."""
    verts, tris, base = [], [], 0
    for poly in polygons:
        k = len(poly)
        if k < 3:
            continue
        verts.append(np.asarray(poly, dtype=np.float64))
        tris.extend((base, base + i, base + i + 1) for i in range(1, k - 1))
        base += k
    if not verts:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3), dtype=np.int32))
    return Mesh(np.concatenate(verts), np.array(tris, dtype=np.int32).reshape(-1, 3))


def hull_mesh(vertices: np.ndarray) -> Mesh:
    """The convex hull of (n, 3) points as triangles (scipy's qhull; the ``mesh`` extra)."""
    from nopath._optional import require

    spatial = require("scipy.spatial", "mesh", "drawing mesh hulls")
    V = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
    try:
        hull = spatial.ConvexHull(V)
    except Exception:  # flat or degenerate: draw the points' box instead
        lo, hi = V.min(axis=0), V.max(axis=0)
        from nopath.model.kinds.spec import box_faces

        m = _fan(box_faces(np.maximum((hi - lo) / 2, 1e-6)))
        return Mesh(m.vertices + (lo + hi) / 2, m.triangles)
    return Mesh(V, hull.simplices.astype(np.int32))


def solid_mesh(kind: int, params, vertices=None, n_around: int = 24) -> Mesh:
    """Triangles of one primitive solid in its own frame (a hull's from its ``vertices``)."""
    spec = BY_CODE.get(int(kind))
    if spec is None:
        raise InputError(f"cannot draw primitive kind {kind}")
    if spec.hull:
        if vertices is None:
            raise InputError("a hull needs its vertices to be drawn")
        return hull_mesh(vertices)
    if spec.faces is None:
        raise InputError(f"cannot draw a {spec.readable} as a solid")
    return _fan(spec.faces(np.asarray(params, dtype=np.float64), n_around))


def plane_patch(R: np.ndarray, t: np.ndarray, centre: np.ndarray, half: float) -> Mesh:
    """A square of half side ``half`` in the plane through ``t`` with normal ``R[:, 2]``,
    centred at the foot of ``centre`` (world frame)."""
    n, u, v = R[:, 2], R[:, 0], R[:, 1]
    c = centre - n * float(n @ (centre - t))
    corners = np.array(
        [c + half * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    )
    return Mesh(corners, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int32))


def _transform(mesh: Mesh, T: np.ndarray) -> Mesh:
    return Mesh(mesh.vertices @ T[:3, :3].T + T[:3, 3], mesh.triangles)


# ------------------------------------------------------------------------------- motions


def _cert_dict(certificate) -> dict:
    if isinstance(certificate, dict):
        return certificate
    if hasattr(certificate, "to_dict"):
        return certificate.to_dict()
    raise InputError(f"expected a Certificate or its JSON dict, got {type(certificate).__name__}")


def _claims(explanation) -> list[dict]:
    """Every removal claim (dict form: removed, status, path), smallest sets first."""
    if explanation is None:
        return []
    d = explanation if isinstance(explanation, dict) else explanation.to_dict()
    if not isinstance(d, dict):
        raise InputError("an explanation must be a dict or an Explanation")
    out = []
    for status in ("sufficient", "insufficient", "undecided"):
        for c in d.get(status) or []:
            if not isinstance(c, dict) or not isinstance(c.get("removed"), list):
                raise InputError(f"explanation: a {status} entry needs a 'removed' list")
            out.append(c)
    return sorted(out, key=lambda c: (len(c["removed"]), list(map(str, c["removed"]))))


def check_matches(scenario, cert: dict) -> None:
    """Raise InputError unless a certificate's dict could be an answer about ``scenario``:
    its dimension, start, goal and obstacle names must be the scenario's."""
    where = f"certificate of {cert.get('problem', '?')!r}"
    d = cert.get("dim")
    if d != scenario.dof:
        raise InputError(f"{where}: it has {d} DOF, scenario {scenario.name} has {scenario.dof}")
    per = np.asarray(scenario.periodic, dtype=bool)
    for key, q in (("start", scenario.start), ("goal", scenario.goal)):
        try:
            c = np.asarray(cert.get(key), dtype=np.float64).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise InputError(f"{where}: '{key}' is not a list of numbers") from exc
        if c.shape != (scenario.dof,):
            raise InputError(f"{where}: '{key}' has {c.size} values, expected {scenario.dof}")
        diff = c - np.asarray(q, dtype=np.float64)
        diff[per] = (diff[per] + np.pi) % (2 * np.pi) - np.pi
        if not np.all(np.abs(diff) <= 1e-6):
            raise InputError(
                f"{where}: its {key} {np.round(c, 4).tolist()} is not scenario "
                f"{scenario.name}'s {np.round(q, 4).tolist()}: it answers another problem"
            )
    names = set(scenario.sdf.obstacle_names)
    unknown = sorted(
        c for c in set(map(str, cert.get("culprits") or [])) - names if not is_limit(c)
    )
    if unknown:
        raise InputError(
            f"{where}: culprit(s) {', '.join(unknown)} are not obstacles of scenario "
            f"{scenario.name} ({', '.join(scenario.scene.names) or 'none'})"
        )


def projection_joints(cert, dof: int, k: int, start=None, goal=None, lower=None, upper=None):
    """The ``k`` joints (ascending) along which the separating points spread most (see
    :func:`nopath.viz.plots.default_projection_joints`, whose rule this extends to k joints);
    fewer DOF than ``k``: every joint, repeated last."""
    from nopath.viz.plots import ranked_projection_joints

    order = ranked_projection_joints(cert, dof, start, goal, lower, upper)
    chosen = sorted(order[: min(k, dof)])
    while len(chosen) < k:
        chosen.append(chosen[-1])
    return tuple(int(j) for j in chosen)


def _boundary(scenario, traced, max_points: int, seed: int) -> Boundary | None:
    tr = None if traced is None else traced.trace
    if tr is None or tr.points is None:
        return None
    from nopath.viz.plots import _separating_mask

    P = np.asarray(tr.points)
    sep = _separating_mask(traced)
    n = len(P)
    rng = np.random.default_rng(seed)
    idx = np.arange(n)
    if n > max_points:  # keep separating points first, then others, each uniformly
        s_idx, o_idx = idx[sep], idx[~sep]
        take_s = min(len(s_idx), max_points)
        take_o = max_points - take_s
        idx = np.sort(
            np.concatenate(
                [
                    rng.choice(s_idx, take_s, replace=False),
                    rng.choice(o_idx, min(take_o, len(o_idx)), replace=False),
                ]
            )
        ).astype(np.int64)
    joints = projection_joints(
        traced, scenario.dof, 3, scenario.start, scenario.goal, scenario.lower, scenario.upper
    )
    return Boundary(
        points=P[idx].astype(np.float64),
        obstacle=np.asarray(tr.point_obstacle)[idx].astype(np.int64),
        separating=sep[idx],
        names=tuple(scenario.sdf.obstacle_names),
        total=n,
        joints=joints,  # type: ignore[arg-type]
    )


def _robot_solids(robot, n_around: int):
    """The drawable robot solids and a function Q (N, d) -> their world poses (N, P, 4, 4)."""
    solids, keep = [], []
    for i, p in enumerate(robot.primitives):
        if p.bounding_radius <= 0:
            continue
        mesh = solid_mesh(p.kind, p.params, p.vertices, n_around)
        link = robot.link_names[p.link]
        solids.append(Solid(p.name or f"{link}/{p.kind_name}#{i}", mesh, "robot", p.kind_name))
        keep.append(i)
    keep_idx = np.array(keep, dtype=np.int64)

    def poses(Q: np.ndarray) -> np.ndarray:
        return robot.primitive_poses(np.atleast_2d(Q))[:, keep_idx]

    return solids, poses


def _motions(scenario, cert: dict, explanation, poses, frames: int):
    """(motions, removal sets): the witness path or the straight motion first, then the
    verified path of each sufficient removal set."""
    per = np.asarray(scenario.periodic, dtype=bool)
    start = np.asarray(scenario.start, dtype=np.float64)
    goal = np.asarray(scenario.goal, dtype=np.float64)
    verdict = cert.get("verdict")
    motions: list[Motion] = []
    path = cert.get("path")
    if path is not None and verdict == "feasible":
        Q = resample_path(np.asarray(path, dtype=np.float64), frames, per)
        motions.append(
            Motion("witness path (verified collision-free)", "witness", Q, poses(Q), False)
        )
    else:
        Q = resample_path(np.stack([start, goal]), frames, per)
        label = "straight start → goal motion"
        collides = verdict in ("infeasible", "not_separated", "unknown")
        if collides:
            label += (
                " (not collision-free: there is no path)"
                if verdict == "infeasible"
                else " (not checked)"
            )
        motions.append(Motion(label, "segment", Q, poses(Q), collides))
    removals = []
    known = set(scenario.scene.names)
    for c in _claims(explanation):
        unknown = sorted(n for n in set(map(str, c["removed"])) - known if not is_limit(n))
        if unknown:
            raise InputError(
                f"explanation names obstacle(s) {', '.join(unknown)} that scenario "
                f"{scenario.name} does not have"
            )
        m = -1
        if c.get("status") == "sufficient" and c.get("path") is not None:
            Q = resample_path(np.asarray(c["path"], dtype=np.float64), frames, per)
            label = "path with " + " + ".join(map(str, c["removed"])) + " removed (verified)"
            motions.append(Motion(label, "removal", Q, poses(Q), False))
            m = len(motions) - 1
        removals.append(RemovalSet(tuple(map(str, c["removed"])), str(c.get("status")), m))
    return motions, removals


def _obstacles(scenario, culprits, solids, motions, goal_poses, n_around: int):
    """(obstacle solids, (lo, hi) bounds of everything drawn but half-spaces); a half-space
    becomes a square patch of its plane under the drawn region."""
    pts = [
        (s.mesh.vertices @ T[:3, :3].T + T[:3, 3])
        for m in motions
        for k in range(0, len(m.poses), max(1, len(m.poses) // 8))
        for s, T in zip(solids, m.poses[k], strict=True)
    ]
    pts += [
        (s.mesh.vertices @ T[:3, :3].T + T[:3, 3]) for s, T in zip(solids, goal_poses, strict=True)
    ]
    obstacles: list[Solid] = []
    planes = []
    for ob in scenario.scene.obstacles:
        spec = BY_CODE[ob.kind]
        role = "culprit" if ob.name in culprits else "obstacle"
        if spec.plane:
            planes.append((len(obstacles), ob, role))
            obstacles.append(
                Solid(ob.name, Mesh(np.zeros((0, 3)), np.zeros((0, 3), np.int32)), role, spec.name)
            )
            continue
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = ob.R, ob.t
        mesh = _transform(solid_mesh(ob.kind, ob.params, None, n_around), T)
        pts.append(mesh.vertices)
        obstacles.append(Solid(ob.name, mesh, role, spec.name))
    allp = np.concatenate([p for p in pts if len(p)]) if pts else np.zeros((1, 3))
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    centre, half = (lo + hi) / 2, float(max(np.max(hi - lo) / 2, 0.25)) * 1.4
    for k, ob, role in planes:
        obstacles[k] = Solid(ob.name, plane_patch(ob.R, ob.t, centre, half), role, "halfspace")
    return obstacles, (lo, hi)


def _best_changes(adjustments) -> list:
    """The best bracket with a path of each adjustment (objects or their dicts)."""
    from nopath.removal.adjust import Bracket

    out = []
    for a in adjustments or []:
        best = a.get("best") if isinstance(a, dict) else a.best
        if isinstance(best, dict):
            best = Bracket.from_dict(best)
        if best is not None and best.b is not None:
            out.append(best)
    return out


def _change_words(b) -> str:
    """``moved 22 cm along +y`` / ``shrunk by 50 %`` / ``upper limit widened by 0.62 rad``."""
    _, hi, unit = b.scaled()
    if b.change == "move":
        return f"moved {hi:.3g} {unit} {b.way}"
    if b.change == "shrink":
        return f"shrunk by {hi:.3g} {unit}"
    return f"{b.direction} limit widened by {hi:.3g} {unit}"


def build_view(
    scenario,
    certificate,
    *,
    traced=None,
    explanation=None,
    text: str = "",
    frames: int = 90,
    max_points: int = 40_000,
    seed: int = 0,
    n_around: int = 24,
    adjustments=None,
) -> ViewData:
    """Build what a 3-D view of one answer draws.

    Args:
        scenario: the :class:`~nopath.scenarios.Scenario` answered.
        certificate: its :class:`~nopath.certificate.Certificate`, or that certificate's JSON
            dict (``Certificate.to_dict()``, as ``nopath certify --json`` writes it).
        traced: a certificate of the same scenario computed with ``CertifyConfig(stream=True)``
            whose traced points become the C-space boundary view (None: no boundary view;
            default: ``certificate`` itself when it carries streamed points).
        explanation: an :class:`~nopath.removal.Explanation` or its dict (removal sets and
            the verified paths of the sufficient ones), or None.
        text: the certificate as text (shown beside the scene).
        frames: configurations per animated motion.
        max_points: most boundary points kept (separating ones first).
        seed: of the boundary subsample.
        n_around: facets around round solids.
        adjustments: :class:`~nopath.removal.Adjustment` objects or their dicts
            (``explain --how-much``): each best change becomes a toggle that draws the
            obstacle where the change puts it (moved or shrunk, the original hidden) and
            plays the path verified there.

    Raises:
        InputError: the certificate does not answer this scenario, or a shape cannot be drawn.
    """
    cert = _cert_dict(certificate)
    check_matches(scenario, cert)
    if traced is None and not isinstance(certificate, dict):
        traced = certificate
    culprits = tuple(map(str, cert.get("culprits") or []))
    solids, poses = _robot_solids(scenario.robot, n_around)
    start = np.asarray(scenario.start, dtype=np.float64)
    goal = np.asarray(scenario.goal, dtype=np.float64)
    motions, removals = _motions(scenario, cert, explanation, poses, frames)
    obstacles, (lo, hi) = _obstacles(scenario, culprits, solids, motions, poses(goal)[0], n_around)
    for bracket in _best_changes(adjustments):
        motion = -1
        if bracket.path is not None:
            Q = resample_path(np.asarray(bracket.path, float), frames, scenario.periodic)
            label = f"path with {bracket.member} changed ({_change_words(bracket)}, verified)"
            motions.append(Motion(label, "change", Q, poses(Q), False))
            motion = len(motions) - 1
        ob = bracket.changed(scenario)
        shown: tuple[str, ...] = ()
        hidden: tuple[str, ...] = ()
        if ob is not None:
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = ob.R, ob.t
            name = f"{ob.name} ({_change_words(bracket)})"
            mesh = _transform(solid_mesh(ob.kind, ob.params, None, n_around), T)
            obstacles.append(Solid(name, mesh, "changed", BY_CODE[ob.kind].name))
            shown, hidden = (name,), (ob.name,)
        removals.append(
            RemovalSet(
                hidden or (bracket.member,),
                "changed",
                motion,
                shown,
                _change_words(bracket) + ": a path (verified)",
            )
        )

    return ViewData(
        problem=str(cert.get("problem") or scenario.name),
        verdict=str(cert.get("verdict")),
        culprits=culprits,
        robot=tuple(solids),
        start_poses=poses(start)[0],
        goal_poses=poses(goal)[0],
        obstacles=tuple(obstacles),
        motions=tuple(motions),
        removals=tuple(removals),
        joint_names=tuple(scenario.robot.joint_names),
        lower=np.asarray(scenario.lower, dtype=np.float64),
        upper=np.asarray(scenario.upper, dtype=np.float64),
        start=start,
        goal=goal,
        boundary=_boundary(scenario, traced, max_points, seed),
        panel=summary_rows(cert),
        text=text,
        proven=bool((cert.get("proof") or {}).get("proven")),
        bounds=np.stack([lo, hi]),
    )
