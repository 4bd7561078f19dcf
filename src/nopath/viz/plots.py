"""Pictures (matplotlib extra, headless): the workspace and the C-space of a scenario.

* :func:`plot_workspace` — the robot at its start (solid) and at its goal (ghosted) among the
  obstacles, culprits in red and the others grey (the paper's Fig. 4). 3D for arms, a top view
  (x-y) for planar 2-DOF arms.
* :func:`plot_cspace_2d` — the whole C-space of a 2-DOF scenario (SDF heat map, zero set,
  traced crossing points).
* :func:`plot_cspace_slice` — a slice of a higher-DOF C-space through start and goal, along
  the joint that blocks and the joint that moves most (:func:`slice_joints`); what ``nopath
  plot`` draws for d > 2.
* :func:`plot_cspace_projection` — the traced crossing points of the separating component(s) of
  a higher-DOF scenario projected on two joints, with the start→goal segment.
* :func:`add_plot_arguments` / :func:`run_plot_command` — the ``nopath plot`` subcommand.

matplotlib is imported lazily, inside the functions, with the Agg backend; without it, a clear
:class:`InputError` names the extra to install.
"""

from __future__ import annotations

import textwrap
from pathlib import Path
from typing import NamedTuple

import numpy as np

from nopath._optional import require
from nopath.cspace.limits import is_limit
from nopath.errors import InputError
from nopath.model.kinds import BY_CODE

#: Face colours of the workspace picture (RGB in [0, 1]).
CULPRIT_COLOR = (0.84, 0.15, 0.16)
#: Obstacles whose removal alone restores a verified path (see :func:`nopath.explain`).
REMOVABLE_COLOR = (0.95, 0.55, 0.05)
OBSTACLE_COLOR = (0.62, 0.62, 0.62)
ROBOT_COLOR = (0.12, 0.38, 0.72)
#: Opacity of the robot drawn at its goal configuration.
GHOST_ALPHA = 0.3
#: Most crossing points drawn in a C-space projection (more are subsampled).
MAX_PROJECTION_POINTS = 200_000
#: Kinds of ``nopath plot --kind``.
PLOT_KINDS = ("workspace", "cspace", "both")

_LIGHT = np.array([0.35, -0.45, 0.82]) / np.linalg.norm([0.35, -0.45, 0.82])


def require_matplotlib():
    """Import matplotlib with the headless Agg backend, or raise InputError naming the extra."""
    matplotlib = require("matplotlib", "plot", "plotting")
    matplotlib.use("Agg")
    return require("matplotlib.pyplot", "plot", "plotting")


class WorkspacePlot(NamedTuple):
    """What :func:`plot_workspace` drew."""

    path: Path
    """The written picture."""
    obstacle_colors: dict[str, tuple[float, float, float]]
    """Face colour (RGB) each obstacle was drawn with, by name (culprits :data:`CULPRIT_COLOR`)."""
    view: str
    """``"3d"`` or ``"top"`` (x-y top view of a planar arm)."""


# ---------------------------------------------------------------------------------- meshes


def _solid_faces(kind: int, params, T: np.ndarray, n_around: int = 18) -> list[np.ndarray]:
    """World-frame polygons (each (k, 3)) of a primitive solid with pose T (4, 4); coarse."""
    p = np.asarray(params, dtype=np.float64)
    spec = BY_CODE.get(kind)
    if spec is None or spec.faces is None:
        raise InputError(f"cannot draw primitive kind {kind}")
    local = spec.faces(p, n_around)
    R, t = T[:3, :3], T[:3, 3]
    return [f @ R.T + t for f in local]


def _shade(faces: list[np.ndarray], rgb, alpha: float) -> np.ndarray:
    """RGBA per face: Lambert-like shading by the face normal (two-sided), for a 3D look."""
    out = np.empty((len(faces), 4))
    base = np.asarray(rgb, dtype=np.float64)
    for i, f in enumerate(faces):
        n = np.cross(f[1] - f[0], f[2] - f[0])
        if len(f) > 3:
            n = n + np.cross(f[2] - f[0], f[3] - f[0])
        norm = np.linalg.norm(n)
        k = 0.55 + 0.45 * abs(float(n @ _LIGHT)) / norm if norm > 0 else 1.0
        out[i, :3] = np.clip(base * k, 0.0, 1.0)
        out[i, 3] = alpha
    return out


def _hull_2d(P: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise, (k, 2)) of 2D points: Andrew's monotone chain."""
    pts = sorted({(float(x), float(y)) for x, y in np.round(P, 12)})
    if len(pts) <= 2:
        return np.array(pts)

    def half(seq):
        h: list = []
        for q in seq:
            while len(h) >= 2 and (
                (h[-1][0] - h[-2][0]) * (q[1] - h[-2][1])
                - (h[-1][1] - h[-2][1]) * (q[0] - h[-2][0])
                <= 0
            ):
                h.pop()
            h.append(q)
        return h

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


# ---------------------------------------------------------------------------------- workspace


def _culprit_names(cert_or_culprits) -> tuple[set[str], str]:
    """(culprit names, title line) from a Certificate or an iterable of names."""
    if hasattr(cert_or_culprits, "verdict"):
        cert = cert_or_culprits
        names = set(cert.culprits)
        culprits = f" - culprits: {', '.join(cert.culprits)}" if cert.culprits else ""
        return names, f"{cert.verdict.replace('_', ' ')}{culprits} (resolution {cert.resolution:g})"
    if cert_or_culprits is None:
        return set(), "obstacles grey"
    if isinstance(cert_or_culprits, str):
        cert_or_culprits = [cert_or_culprits]
    names = [str(n) for n in cert_or_culprits]
    return set(names), f"culprits: {', '.join(names)}" if names else "no culprits"


def _is_planar(scenario) -> bool:
    return scenario.dof == 2


def _robot_solids(scenario, q, n_around: int = 18) -> list[list[np.ndarray]]:
    """Faces of each drawable robot primitive at configuration q (degenerate ones skipped)."""
    poses = scenario.robot.primitive_poses(np.asarray(q, dtype=np.float64)[None, :])[0]
    return [
        _solid_faces(p.kind, p.params, poses[i], n_around)
        for i, p in enumerate(scenario.robot.primitives)
        if p.bounding_radius > 0
    ]


def _skeleton(scenario, q) -> np.ndarray:
    """Segments (J, 2, 3) from each joint's parent link origin to its child link origin."""
    T = scenario.robot.fk(np.asarray(q, dtype=np.float64))
    segs = [(T[j.parent][:3, 3], T[j.child][:3, 3]) for j in scenario.robot.joints]
    return np.array(segs).reshape(-1, 2, 3)


def plot_workspace(
    scenario,
    cert_or_culprits,
    path: str | Path,
    *,
    elev: float = 18.0,
    azim: float | None = None,
    dpi: int = 100,
    figsize: tuple[float, float] = (6.4, 5.6),
    removable=(),
) -> WorkspacePlot:
    """Write the workspace picture of a scenario to ``path`` (the paper's Fig. 4).

    The robot is drawn at its start (solid) and at its goal (ghosted, alpha
    :data:`GHOST_ALPHA`) among the obstacles: culprits red, the others grey, and obstacles in
    ``removable`` (each alone a sufficient removal, see :func:`nopath.explain`) orange. Planar
    2-DOF arms are drawn as a top view (x-y shadows of the solids), others in 3D.

    Args:
        scenario: a :class:`~nopath.scenarios.Scenario` (or a built-in name / file path).
        cert_or_culprits: a :class:`~nopath.certificate.Certificate` (verdict and culprits in
            the title), an iterable of culprit obstacle names, or ``None``.
        path: output file (PNG; the extension picks the format).
        elev, azim: 3D view angles in degrees; ``azim=None`` looks at the arm from 30 degrees
            to the side of the direction in which it reaches at the goal.
        dpi, figsize: picture size.

    Raises:
        InputError: matplotlib missing, or an unknown culprit name.
    """
    from nopath.scenarios import load_scenario

    plt = require_matplotlib()
    sc = load_scenario(scenario)
    culprits, subtitle = _culprit_names(cert_or_culprits)
    names = list(sc.sdf.obstacle_names)  # obstacles, then self-collision pairs (in the title)
    unknown = sorted(c for c in culprits - set(names) if not is_limit(c))
    if unknown:
        raise InputError(
            f"{sc.name}: unknown culprit obstacle(s) {', '.join(unknown)}; "
            f"obstacles: {', '.join(names)}"
        )
    colors = {n: (CULPRIT_COLOR if n in culprits else OBSTACLE_COLOR) for n in names}
    for n in removable:
        if n not in colors:
            raise InputError(f"{sc.name}: unknown obstacle {n!r} to colour as removable")
        colors[n] = REMOVABLE_COLOR
    if _is_planar(sc):
        fig = _workspace_top(plt, sc, colors, figsize, dpi)
        view = "top"
    else:
        fig = _workspace_3d(plt, sc, colors, figsize, dpi, elev, azim)
        view = "3d"
    fig.suptitle(textwrap.fill(f"{sc.name}: {subtitle}", 90), fontsize=9)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return WorkspacePlot(path, colors, view)


def _legend_handles(colors: dict):
    from matplotlib.patches import Patch

    handles = [
        Patch(facecolor=ROBOT_COLOR, edgecolor="k", lw=0.5, label="robot at start"),
        Patch(
            facecolor=ROBOT_COLOR, alpha=GHOST_ALPHA, edgecolor="k", lw=0.5, label="robot at goal"
        ),
    ]
    red = sorted(n for n, c in colors.items() if c == CULPRIT_COLOR)
    orange = sorted(n for n, c in colors.items() if c == REMOVABLE_COLOR)
    grey = sorted(n for n, c in colors.items() if c not in (CULPRIT_COLOR, REMOVABLE_COLOR))
    if orange:
        label = textwrap.fill("removing any one opens a path: " + ", ".join(orange), 48)
        handles.append(Patch(facecolor=REMOVABLE_COLOR, label=label))
    if red:
        label = textwrap.fill("culprit: " + ", ".join(red), 48)
        handles.append(Patch(facecolor=CULPRIT_COLOR, label=label))
    if grey:
        label = textwrap.fill("other: " + ", ".join(grey), 48)
        handles.append(Patch(facecolor=OBSTACLE_COLOR, label=label))
    return handles


def _workspace_3d(plt, sc, colors, figsize, dpi, elev, azim):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection

    faces: list[np.ndarray] = []
    rgba: list[np.ndarray] = []
    for q, alpha in ((sc.start, 1.0), (sc.goal, GHOST_ALPHA)):
        for solid in _robot_solids(sc, q):
            faces += solid
            rgba.append(_shade(solid, ROBOT_COLOR, alpha))
    halfspaces = []
    for ob in sc.scene.obstacles:
        if BY_CODE[ob.kind].plane:
            halfspaces.append(ob)
            continue
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = ob.R, ob.t
        solid = _solid_faces(ob.kind, ob.params, T)
        faces += solid
        rgba.append(
            _shade(solid, colors[ob.name], 0.9 if colors[ob.name] == CULPRIT_COLOR else 0.55)
        )
    skel = np.concatenate([_skeleton(sc, sc.start), _skeleton(sc, sc.goal)])
    allv = np.concatenate([np.concatenate(faces), skel.reshape(-1, 3)])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    centre, half = (lo + hi) / 2, np.maximum((hi - lo) / 2, 0.05) * 1.08
    for ob in halfspaces:  # a patch of the plane under the drawn region
        n, u, v = ob.R[:, 2], ob.R[:, 0], ob.R[:, 1]
        c = centre - n * float(n @ (centre - ob.t))
        s = float(np.linalg.norm(half))
        patch = np.array([c + s * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))])
        patch = np.clip(patch, centre - half, centre + half)
        faces.append(patch)
        rgba.append(_shade([patch], colors[ob.name], 0.35))

    fig = plt.figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    coll = Poly3DCollection(faces, facecolors=np.concatenate(rgba), edgecolors=(0, 0, 0, 0.15))
    coll.set_linewidth(0.3)
    ax.add_collection3d(coll)
    ax.add_collection3d(Line3DCollection(skel, colors="k", linewidths=0.8))
    ax.set_xlim(centre[0] - half[0], centre[0] + half[0])
    ax.set_ylim(centre[1] - half[1], centre[1] + half[1])
    ax.set_zlim(centre[2] - half[2], centre[2] + half[2])
    ax.set_box_aspect(tuple(2 * half), zoom=1.1)
    ax.view_init(elev=elev, azim=_default_azim(sc) if azim is None else azim)
    ax.set_xlabel("x [m]", fontsize=8)
    ax.set_ylabel("y [m]", fontsize=8)
    ax.set_zlabel("z [m]", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(handles=_legend_handles(colors), loc="upper left", fontsize=7, framealpha=0.85)
    return fig


def _default_azim(sc) -> float:
    """Azimuth (degrees) 30 degrees off the horizontal direction the arm reaches at its goal."""
    poses = sc.robot.primitive_poses(np.asarray(sc.goal, dtype=np.float64)[None, :])[0]
    reach = poses[:, :2, 3].mean(axis=0) - sc.robot.base_pose[:2, 3]
    if np.linalg.norm(reach) < 1e-6:
        return -60.0
    return float(np.degrees(np.arctan2(reach[1], reach[0]))) - 30.0


def _workspace_top(plt, sc, colors, figsize, dpi):
    from matplotlib.patches import Polygon

    fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    pts = []
    for ob in sc.scene.obstacles:
        if BY_CODE[ob.kind].plane:
            continue  # planar arms: a floor under the plane has no top-view shadow
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = ob.R, ob.t
        hull = _hull_2d(np.concatenate(_solid_faces(ob.kind, ob.params, T, 64))[:, :2])
        red = colors[ob.name] == CULPRIT_COLOR
        ax.add_patch(
            Polygon(
                hull, facecolor=colors[ob.name], edgecolor="k", lw=0.6, alpha=0.9 if red else 0.6
            )
        )
        ax.annotate(ob.name, ob.t[:2], ha="center", va="center", fontsize=7)
        pts.append(hull)
    for q, alpha, z in ((sc.goal, GHOST_ALPHA, 2), (sc.start, 1.0, 3)):
        for solid in _robot_solids(sc, q, 48):
            hull = _hull_2d(np.concatenate(solid)[:, :2])
            ax.add_patch(
                Polygon(hull, facecolor=ROBOT_COLOR, edgecolor="k", lw=0.5, alpha=alpha, zorder=z)
            )
            pts.append(hull)
        skel = _skeleton(sc, q)
        joints = skel[:, 1, :2]
        ax.plot(*joints.T, "o", color="w", mec="k", ms=3.5, alpha=max(alpha, 0.5), zorder=z + 0.5)
    base = sc.robot.base_pose[:2, 3]
    ax.plot(*base, "s", color="k", ms=6, zorder=5, label="base")
    allp = np.concatenate(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    m = 0.06 * float(np.max(hi - lo))
    ax.set_xlim(lo[0] - m, hi[0] + m)
    ax.set_ylim(lo[1] - m, hi[1] + m)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(handles=_legend_handles(colors), loc="best", fontsize=7, framealpha=0.85)
    return fig


# ---------------------------------------------------------------------------------- C-space


def plot_cspace_2d(scenario, cert, path: str | Path, grid: int = 300) -> Path:
    """Write the C-space picture of a 2-DOF scenario to ``path`` (PNG).

    SDF heat map over the joint-limit box, the zero level set, the traced crossing points
    coloured by obstacle (separating components drawn bold), start, goal and the segment.
    """
    plt = require_matplotlib()
    if scenario.dof != 2:
        raise InputError(
            f"the C-space picture needs a 2-DOF scenario; {scenario.name} has {scenario.dof}"
        )
    lo, hi = scenario.lower, scenario.upper
    a = np.linspace(lo[0], hi[0], grid)
    b = np.linspace(lo[1], hi[1], grid)
    A, B = np.meshgrid(a, b)
    Q = np.stack([A.ravel(), B.ravel()], axis=1)
    vals, _ = scenario.sdf(Q)
    V = vals.reshape(A.shape)

    fig, ax = plt.subplots(figsize=(6.4, 5.6), dpi=110)
    vmax = float(np.max(np.abs(V))) or 1.0
    im = ax.pcolormesh(A, B, V, cmap="RdBu", vmin=-vmax, vmax=vmax, shading="auto", alpha=0.75)
    fig.colorbar(im, ax=ax, label="signed distance sdf(q) [m]")
    ax.contour(A, B, V, levels=[0.0], colors="k", linewidths=0.6)
    names = list(scenario.sdf.obstacle_names)
    colors = plt.get_cmap("Dark2")
    tr = cert.trace
    if tr is not None and tr.points is not None and len(tr.points):
        sep_ids = {c.id for c in cert.components if c.separating}
        for oid in np.unique(tr.point_obstacle):
            sel = tr.point_obstacle == oid
            label = names[oid] if 0 <= oid < len(names) else f"obstacle {oid}"
            is_sep = np.isin(tr.edge_component[sel], list(sep_ids))
            pts = tr.points[sel]
            col = colors(int(oid) % 8)
            if np.any(is_sep):
                ax.scatter(*pts[is_sep].T, s=5, color=col, label=f"{label} (separating)")
            if np.any(~is_sep):
                ax.scatter(*pts[~is_sep].T, s=1.5, color=col, alpha=0.6, label=label)
    s, g = scenario.start, scenario.goal
    ax.plot([s[0], g[0]], [s[1], g[1]], "k--", lw=1, label="start-goal segment")
    ax.plot(*s, "o", color="limegreen", mec="k", ms=8, label="start")
    ax.plot(*g, "*", color="gold", mec="k", ms=12, label="goal")
    jn = scenario.robot.joint_names
    ax.set_xlabel(f"{jn[0]} [rad]")
    ax.set_ylabel(f"{jn[1]} [rad]")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    verdict = cert.verdict.replace("_", " ")
    culprits = f" - culprits: {', '.join(cert.culprits)}" if cert.culprits else ""
    ax.set_title(
        f"{scenario.name}: {verdict}{culprits}\nresolution {cert.resolution:g}", fontsize=9
    )
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def _check_joints(joints, dof: int) -> tuple[int, int] | None:
    if joints is None:
        return None
    j = tuple(joints)
    if len(j) != 2 or not all(isinstance(v, (int, np.integer)) for v in j):
        raise InputError(f"joints must be two joint indices, got {joints!r}")
    i, k = int(j[0]), int(j[1])
    if not (0 <= i < dof and 0 <= k < dof):
        raise InputError(f"joints {i} {k} out of range: the scenario has joints 0..{dof - 1}")
    if i == k:
        raise InputError(f"joints must be two different joints, got {i} {k}")
    return i, k


def default_projection_joints(
    cert, dof: int, start=None, goal=None, lower=None, upper=None
) -> tuple[int, int]:
    """The two joints (ascending) along which the separating components' points spread most.

    The extent is measured inside the joint-limit box (``lower``, ``upper``; the trace runs in
    a slightly larger box), relative to each joint's range. Extents within 5 % of each other
    count as equal and are then ordered by how far the joint moves from ``start`` to ``goal``
    (a boundary that fills the box in every joint is best seen along the joints the segment
    moves). Falls back to all traced points when no component separates, and to the joints
    that move most (or 0, 1) when nothing was traced.
    """
    order = ranked_projection_joints(cert, dof, start, goal, lower, upper)[:2]
    return int(min(order)), int(max(order))


def ranked_projection_joints(
    cert, dof: int, start=None, goal=None, lower=None, upper=None
) -> list[int]:
    """Every joint, best first by the rule of :func:`default_projection_joints`."""
    move = np.zeros(dof) if start is None or goal is None else np.abs(np.subtract(goal, start))
    tr = cert.trace
    if tr is None or tr.points is None or len(tr.points) == 0:
        return [int(j) for j in np.lexsort((np.arange(dof), -move))]
    sep = _separating_mask(cert)
    P = tr.points[sep] if np.any(sep) else tr.points
    if lower is not None and upper is not None:
        lo, hi = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
        P = np.clip(P, lo, hi)
        span = np.where(hi > lo, hi - lo, 1.0)
    else:
        span = np.ones(dof)
    extent = (P.max(axis=0) - P.min(axis=0)) / span
    bucket = np.round(extent / (0.05 * max(float(extent.max()), 1e-12)))
    return [int(j) for j in np.lexsort((np.arange(dof), -move, -bucket))]


def _separating_mask(cert) -> np.ndarray:
    tr = cert.trace
    sep_ids = [c.id for c in cert.components if c.separating]
    return np.isin(tr.edge_component, sep_ids)


def _slab_mask(P: np.ndarray, start, goal, others: list[int], half_width: float) -> np.ndarray:
    """Points whose coordinates in ``others`` lie within ``half_width`` of the start→goal segment
    (projected on those coordinates): the section of the boundary through the segment."""
    if not others:
        return np.ones(len(P), dtype=bool)
    X = P[:, others]
    a = np.asarray(start, dtype=np.float64)[others]
    u = np.asarray(goal, dtype=np.float64)[others] - a
    uu = float(u @ u)
    t = np.clip((X - a) @ u / uu, 0.0, 1.0) if uu > 0 else np.zeros(len(P))
    return np.linalg.norm(X - (a + t[:, None] * u), axis=1) <= half_width


def _scatter_boundary(plt, ax, cert, shown, joints, others, names):
    """Draw the traced points: non-separating grey, separating by obstacle (faint), the section
    through the segment bold. Returns (legend handles, points in the section)."""
    from matplotlib.lines import Line2D

    jx, jy = joints
    tr = cert.trace
    s, g = np.asarray(cert.start), np.asarray(cert.goal)
    cmap = plt.get_cmap("tab10")
    handles = []
    n_section = 0
    if not len(shown):
        return handles, n_section
    Ps, os_ = tr.points[shown], tr.point_obstacle[shown]
    ss = _separating_mask(cert)[shown]
    near = _slab_mask(Ps, s, g, others, float(cert.resolution))
    faint = float(np.clip(3000.0 / max(len(shown), 1), 0.1, 3.0))
    if np.any(~ss):
        ax.scatter(Ps[~ss, jx], Ps[~ss, jy], s=faint, color="0.85", lw=0, rasterized=True)
        handles.append(Line2D([], [], ls="", marker="o", color="0.75", label="not separating"))
    for o in np.unique(os_[ss]):
        m = ss & (os_ == o)
        col = cmap(int(o) % 10)
        ax.scatter(Ps[m, jx], Ps[m, jy], s=faint, color=col, alpha=0.2, lw=0, rasterized=True)
        mn = m & near
        n_section += int(np.count_nonzero(mn))
        ax.scatter(Ps[mn, jx], Ps[mn, jy], s=4, color=col, lw=0, rasterized=True)
        label = names[o] if 0 <= o < len(names) else f"obstacle {o}"
        handles.append(Line2D([], [], ls="", marker="o", color=col, label=label))
    return handles, n_section


def plot_cspace_projection(
    scenario,
    cert,
    path: str | Path,
    joints: tuple[int, int] | None = None,
    *,
    seed: int = 0,
    dpi: int = 100,
) -> Path:
    """Write the traced boundary of a scenario projected on two joints to ``path`` (PNG).

    Crossing points of the separating component(s) are coloured by obstacle name: faint for
    the whole projection, bold for the section through the start→goal segment (points whose
    other joints lie within one resolution of the segment's). Points of non-separating
    components are light grey; start, goal and the segment are projected too. More than
    :data:`MAX_PROJECTION_POINTS` points are subsampled (``seed``).

    Args:
        scenario: the certified scenario.
        cert: its certificate, computed with ``CertifyConfig(stream=True)``.
        path: output file.
        joints: the two joint indices (x, y); default :func:`default_projection_joints`.

    Raises:
        InputError: matplotlib missing, joints out of range or equal, or a certificate
            without a streamed trace.
    """
    plt = require_matplotlib()
    d = scenario.dof
    if d < 2:
        raise InputError(f"a C-space projection needs at least 2 DOF; {scenario.name} has {d}")
    tr = cert.trace
    if tr is None or tr.points is None:
        raise InputError(
            "the C-space projection needs the traced points: "
            "certify with CertifyConfig(stream=True)"
        )
    s, g = np.asarray(scenario.start), np.asarray(scenario.goal)
    jx, jy = _check_joints(joints, d) or default_projection_joints(
        cert, d, s, g, scenario.lower, scenario.upper
    )
    names = list(scenario.sdf.obstacle_names)  # obstacles, then self-collision pairs
    P = tr.points
    shown = np.arange(len(P))
    if len(P) > MAX_PROJECTION_POINTS:
        rng = np.random.default_rng(seed)
        shown = np.sort(rng.choice(len(P), MAX_PROJECTION_POINTS, replace=False))
    others = [k for k in range(d) if k not in (jx, jy)]

    fig, ax = plt.subplots(figsize=(7.6, 5.4), dpi=dpi)
    handles, n_section = _scatter_boundary(plt, ax, cert, shown, (jx, jy), others, names)
    handles.append(
        ax.plot([s[jx], g[jx]], [s[jy], g[jy]], "k--", lw=1.2, label="start-goal segment")[0]
    )
    handles.append(ax.plot(s[jx], s[jy], "o", color="limegreen", mec="k", ms=8, label="start")[0])
    handles.append(ax.plot(g[jx], g[jy], "*", color="gold", mec="k", ms=13, label="goal")[0])
    lo, hi = scenario.lower, scenario.upper
    for lim, j in ((ax.set_xlim, jx), (ax.set_ylim, jy)):
        pad = 0.03 * (hi[j] - lo[j]) if hi[j] > lo[j] else 0.1
        lim(lo[j] - pad, hi[j] + pad)
    jn = scenario.robot.joint_names
    ax.set_xlabel(f"q{jx}: {jn[jx]}")
    ax.set_ylabel(f"q{jy}: {jn[jy]}")
    ax.grid(alpha=0.3)
    verdict = cert.verdict.replace("_", " ")
    culprits = f" - culprits: {', '.join(cert.culprits)}" if cert.culprits else ""
    count = f"{len(shown):,} of {len(P):,}" if len(shown) < len(P) else f"{len(P):,}"
    fixed = ", ".join(f"q{k}" for k in others)
    section = f"; bold: section through the segment ({fixed} within {cert.resolution:g})"
    ax.set_title(
        textwrap.fill(f"{scenario.name}: {verdict}{culprits}", 90)
        + "\n"
        + textwrap.fill(
            f"traced boundary ({count} points, resolution {cert.resolution:g}) "
            f"projected on joints {jx}, {jy}" + (section if others and n_section else ""),
            100,
        ),
        fontsize=7.5,
    )
    ax.legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.85
    )
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def slice_joints(scenario, samples: int = 400) -> tuple[int, int]:
    """The two joints (x, y) that best show why start and goal are apart.

    x: the joint along which the straight start→goal motion crosses the obstacle boundary most
    squarely (the largest component of the boundary's normal, the finite-difference gradient of
    the signed distance at each sampled crossing, each joint scaled to its range): the joint
    that blocks. y: of the others, the one that moves most from start to goal (so that start
    and goal are apart in the picture); the next joint by normal when nothing else moves.
    Without a crossing, the two joints that move most.
    """
    s, g = np.asarray(scenario.start, float), np.asarray(scenario.goal, float)
    d = len(s)
    span = np.where(scenario.upper > scenario.lower, scenario.upper - scenario.lower, 1.0)
    move = np.abs(g - s) / span
    t = np.linspace(0.0, 1.0, samples)
    Q = s[None] + t[:, None] * (g - s)[None]
    f = np.asarray(scenario.sdf(Q)[0])
    cross = np.flatnonzero((f[:-1] > 0) != (f[1:] > 0))
    score = np.zeros(d)
    h = 1e-4 * span
    for i in cross:
        q = 0.5 * (Q[i] + Q[i + 1])
        E = np.diag(h)
        fp, fm = scenario.sdf(q[None] + E)[0], scenario.sdf(q[None] - E)[0]
        grad = (np.asarray(fp) - np.asarray(fm)) / (2 * h) * span  # per unit of each range
        n = float(np.linalg.norm(grad))
        if n > 0 and np.all(np.isfinite(grad)):
            score += np.abs(grad) / n
    order = list(np.lexsort((np.arange(d), -move, -score)))
    if not np.any(score > 0):
        order = list(np.lexsort((np.arange(d), -move)))
    jx = int(order[0])
    rest = [j for j in order[1:]]
    moving = [j for j in rest if move[j] > 1e-9]
    jy = int(max(moving, key=lambda j: (move[j], -j)) if moving else rest[0])
    return jx, jy


def _slice_configurations(s, g, jx, jy, U, V) -> np.ndarray:
    """(N, d) configurations of the slice: joints ``jx``, ``jy`` at ``U``, ``V`` (N,), every
    other joint where the start→goal segment is at the nearest point of its (jx, jy) shadow.
    The slice contains the whole segment, start and goal."""
    a = np.array([s[jx], s[jy]])
    u = np.array([g[jx] - s[jx], g[jy] - s[jy]])
    uu = float(u @ u)
    X = np.stack([U, V], axis=1)
    t = np.clip((X - a) @ u / uu, 0.0, 1.0) if uu > 0 else np.zeros(len(U))
    Q = s[None] + t[:, None] * (g - s)[None]
    Q[:, jx], Q[:, jy] = U, V
    return Q


def plot_cspace_slice(
    scenario, cert, path: str | Path, joints: tuple[int, int] | None = None, grid: int = 220
) -> Path:
    """Write a slice of the C-space through start and goal to ``path`` (PNG): d > 2 scenarios.

    The picture spans two joints (default :func:`slice_joints`: the one that blocks, and the
    one that moves most); every other joint follows the start→goal segment, so the straight
    motion, start and goal all lie in the slice. Each point is coloured by what the robot hits
    there (the culprits in warm colours, other obstacles grey, free space white), the boundary
    is drawn, and start, goal and the segment are marked. The slice is computed from the
    signed distance at ``grid``² configurations, not from the traced points: it shows the
    obstacles exactly, but only in this slice (a gap can lie outside it).
    """
    plt = require_matplotlib()
    from matplotlib.colors import ListedColormap
    from matplotlib.patches import Patch

    d = scenario.dof
    if d < 2:
        raise InputError(f"a C-space slice needs at least 2 DOF; {scenario.name} has {d}")
    jx, jy = _check_joints(joints, d) or slice_joints(scenario)
    s, g = np.asarray(scenario.start, float), np.asarray(scenario.goal, float)
    lo, hi = scenario.lower, scenario.upper
    xs = np.linspace(lo[jx], hi[jx], grid)
    ys = np.linspace(lo[jy], hi[jy], grid)
    U, V = np.meshgrid(xs, ys)
    Q = _slice_configurations(s, g, jx, jy, U.ravel(), V.ravel())
    f, ids = scenario.sdf(Q)
    f, ids = np.asarray(f).reshape(U.shape), np.asarray(ids).reshape(U.shape)
    names = list(scenario.sdf.obstacle_names)
    culprits = set(cert.culprits) if cert is not None else set()
    hit = sorted({int(i) for i in np.unique(ids[f <= 0])})
    warm = plt.get_cmap("autumn")
    greys = ["0.55", "0.68", "0.78", "0.45"]
    colours, handles = ["white"], []
    code = np.zeros(U.shape, dtype=int)
    n_c = max(1, sum(1 for i in hit if 0 <= i < len(names) and names[i] in culprits))
    k_c = k_o = 0
    for k, i in enumerate(hit, 1):
        name = names[i] if 0 <= i < len(names) else f"obstacle {i}"
        if name in culprits:
            col = warm(0.15 + 0.7 * k_c / max(n_c - 1, 1))
            k_c += 1
        else:
            col = greys[k_o % len(greys)]
            k_o += 1
        colours.append(col)
        code[(f <= 0) & (ids == i)] = k
        handles.append(Patch(color=col, label=name + (" (culprit)" if name in culprits else "")))
    fig, ax = plt.subplots(figsize=(7.6, 5.4), dpi=100)
    ax.pcolormesh(xs, ys, code, cmap=ListedColormap(colours), vmin=0, vmax=len(colours) - 1,
                  shading="auto", rasterized=True)  # fmt: skip
    ax.contour(xs, ys, f, levels=[0.0], colors="k", linewidths=0.8)
    handles.append(
        ax.plot([s[jx], g[jx]], [s[jy], g[jy]], "k--", lw=1.2, label="start-goal motion")[0]
    )
    handles.append(ax.plot(s[jx], s[jy], "o", color="limegreen", mec="k", ms=8, label="start")[0])
    handles.append(ax.plot(g[jx], g[jy], "*", color="gold", mec="k", ms=13, label="goal")[0])
    jn = scenario.robot.joint_names
    ax.set_xlabel(f"{jn[jx]} (joint {jx})")
    ax.set_ylabel(f"{jn[jy]} (joint {jy})")
    verdict = cert.verdict.replace("_", " ") if cert is not None else ""
    others = [jn[k] for k in range(d) if k not in (jx, jy)]
    sub = (
        f"slice through start and goal: {', '.join(others)} follow the straight motion"
        if others
        else "the whole C-space"
    )
    ax.set_title(
        textwrap.fill(f"{scenario.name}: {verdict}", 90) + "\n" + textwrap.fill(sub, 100),
        fontsize=8,
    )
    ax.legend(
        handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, framealpha=0.85
    )
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


# ---------------------------------------------------------------------------------- CLI
