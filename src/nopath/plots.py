"""Pictures (matplotlib extra, headless): the C-space of 2-DOF scenarios.

matplotlib is imported lazily, inside the functions; without it, a clear :class:`InputError`
names the extra to install.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nopath.errors import InputError


def require_matplotlib():
    """Import matplotlib with the headless Agg backend, or raise InputError naming the extra."""
    try:
        import matplotlib
    except ImportError:
        raise InputError(
            "plotting needs matplotlib: install the extra with  pip install 'nopath[plot]'"
        ) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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
    names = list(scenario.scene.names)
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
