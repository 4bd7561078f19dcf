"""``nopath report``: one self-contained HTML file of an answer (:func:`report_html`,
:func:`write_report`).

The file needs no network and no server: it opens from a ``file://`` URL. It holds the 3-D
scene of :mod:`nopath.viz.scene3d` (drawn by nopath's own small WebGL script, in the page:
orbit with the mouse, names on hover, a timeline with a play button, removal sets as toggles),
the traced boundary as a 3-D point cloud over any three joints, the certificate's text, the
removal table and, when matplotlib is installed, the C-space picture of ``nopath plot``.
Arrays travel as base64 of little-endian float32 / uint32 / uint16 inside a JSON block.
"""

from __future__ import annotations

import base64
import html
import json
from importlib import resources
from pathlib import Path

import numpy as np

from nopath._atomic import atomic_path
from nopath.certificate.summary import headline
from nopath.cspace.limits import is_limit, limit_words
from nopath.viz.scene3d import (
    CHANGED_RGB,
    CULPRIT_RGB,
    GHOST_OPACITY,
    OBSTACLE_RGB,
    OTHER_POINT_RGB,
    PALETTE,
    ROBOT_RGB,
    ViewData,
)


def _b64(a: np.ndarray, dtype) -> str:
    return base64.b64encode(
        np.ascontiguousarray(a, dtype=np.dtype(dtype).newbyteorder("<")).tobytes()
    ).decode()


def _poses34(T: np.ndarray) -> str:
    """(..., 4, 4) poses -> base64 float32 of their top (3, 4) rows, row-major."""
    return _b64(np.asarray(T)[..., :3, :4], np.float32)


def view_payload(view: ViewData) -> dict:
    """The JSON the page's script reads (every array base64-encoded)."""
    payload: dict = {
        "problem": view.problem,
        "verdict": view.verdict,
        "culprits": list(view.culprits),
        "colors": {
            "robot": list(ROBOT_RGB),
            "culprit": list(CULPRIT_RGB),
            "obstacle": list(OBSTACLE_RGB),
            "other": list(OTHER_POINT_RGB),
            "changed": list(CHANGED_RGB),
        },
        "palette": [list(c) for c in PALETTE],
        "ghost": GHOST_OPACITY,
        "bounds": view.bounds.tolist(),
        "robot": [
            {
                "name": s.name,
                "kind": s.kind,
                "v": _b64(s.mesh.vertices, np.float32),
                "t": _b64(s.mesh.triangles, np.uint32),
            }
            for s in view.robot
        ],
        "obstacles": [
            {
                "name": s.name,
                "role": s.role,
                "kind": s.kind,
                "v": _b64(s.mesh.vertices, np.float32),
                "t": _b64(s.mesh.triangles, np.uint32),
            }
            for s in view.obstacles
        ],
        "goal_poses": _poses34(view.goal_poses),
        "motions": [
            {
                "label": m.label,
                "source": m.source,
                "collides": bool(m.collides),
                "frames": len(m.configs),
                "poses": _poses34(m.poses),
                "configs": _b64(m.configs, np.float32),
            }
            for m in view.motions
        ],
        "removals": [
            {
                "removed": list(r.removed),
                "shown": list(r.shown),
                "status": r.status,
                "words": r.words,
                "motion": r.motion,
            }
            for r in view.removals
        ],
        "joints": list(view.joint_names),
        "lower": view.lower.tolist(),
        "upper": view.upper.tolist(),
        "start": view.start.tolist(),
        "goal": view.goal.tolist(),
        "boundary": None,
    }
    b = view.boundary
    if b is not None and len(b.points):
        lo = np.minimum(b.points.min(axis=0), view.lower)
        hi = np.maximum(b.points.max(axis=0), view.upper)
        span = np.where(hi > lo, hi - lo, 1.0)
        q = np.round((b.points - lo) / span * 65535).clip(0, 65535)
        payload["boundary"] = {
            "n": len(b.points),
            "total": int(b.total),
            "lo": lo.tolist(),
            "hi": (lo + span).tolist(),
            "q": _b64(q.reshape(-1), np.uint16),
            "obstacle": _b64(np.clip(b.obstacle, -1, 32767), np.int16),
            "sep": _b64(b.separating, np.uint8),
            "names": list(b.names),
            "joints": list(b.joints),
        }
    return payload


def _asset(name: str) -> str:
    return resources.files("nopath.viz").joinpath("assets", name).read_text(encoding="utf-8")


def _swatch(rgb) -> str:
    r, g, b = (round(255 * c) for c in rgb)
    return f"<span class='swatch' style='background:rgb({r},{g},{b})'></span>"


def _legend(view: ViewData) -> str:
    """Scene legend, and the colours of the obstacles recorded on the boundary."""
    e = html.escape
    rows = [
        f"<div>{_swatch(ROBOT_RGB)}robot at the timeline's frame (solid), "
        "at the goal (faint)</div>",
    ]
    culprits = [s.name for s in view.obstacles if s.role == "culprit"]
    others = [s.name for s in view.obstacles if s.role != "culprit"]
    if culprits:
        rows.append(f"<div>{_swatch(CULPRIT_RGB)}culprit: {e(', '.join(culprits))}</div>")
    if others:
        rows.append(f"<div>{_swatch(OBSTACLE_RGB)}other: {e(', '.join(others))}</div>")
    drawn = {s.name for s in view.obstacles}
    self_pairs = [c for c in view.culprits if c not in drawn and c.startswith("self:")]
    if self_pairs:
        rows.append(f"<div>self-collision culprits: {e(', '.join(self_pairs))}</div>")
    limits = [limit_words(c) for c in view.culprits if is_limit(c)]
    if limits:
        rows.append(f"<div>joint-limit culprits: {e(', '.join(limits))}</div>")
    return "".join(rows)


def _boundary_legend(view: ViewData) -> str:
    b = view.boundary
    if b is None:
        return ""
    e = html.escape
    ids = sorted({int(o) for o in np.unique(b.obstacle[b.separating])})
    rows = [
        f"<div>{_swatch(PALETTE[max(o, 0) % len(PALETTE)])}"
        f"{e(b.names[o] if 0 <= o < len(b.names) else 'no obstacle recorded')}</div>"
        for o in ids
    ]
    if np.any(~b.separating):
        rows.append(f"<div>{_swatch(OTHER_POINT_RGB)}on no separating component</div>")
    rows.append(
        f"<div>{_swatch((0.2, 0.8, 0.2))}start, {_swatch((0.95, 0.75, 0.05))}goal, "
        f"{_swatch((0.1, 0.1, 0.1))}the timeline's configuration; the line is the start → goal "
        "segment, the thin dark one the motion shown</div>"
    )
    return "".join(rows)


def _removal_rows(view: ViewData) -> tuple[str, str]:
    """(toggles of the side panel, rows of the removal table)."""
    e = html.escape
    toggles, rows = [], []
    for i, r in enumerate(view.removals):
        toggles.append(
            f"<label class='{e(r.status)}'><input type='checkbox' data-index='{i}'> "
            f"{e(r.action)} — {e(r.words)}</label>"
        )
        rows.append(f"<tr><td>{e(r.action)}</td><td>{e(r.words)}</td></tr>")
    return "".join(toggles), "".join(rows)


def report_html(view: ViewData, *, cspace_png: bytes | None = None, explained: bool = True) -> str:
    """The report page as one string (UTF-8 HTML, nothing loaded from elsewhere).

    Args:
        view: from :func:`nopath.viz.scene3d.build_view`.
        cspace_png: a C-space picture to include (PNG bytes), or None.
        explained: whether a removal search ran (an empty removal list then says so).
    """
    e = html.escape
    data = json.dumps(view_payload(view), separators=(",", ":")).replace("</", "<\\/")
    panel = "".join(
        f"<tr><td>{e(k)}</td><td>{e(v)}</td></tr>" for k, v in view.panel.items() if k != "verdict"
    )
    toggles, removal_rows = _removal_rows(view)
    if not view.removals:
        toggles = (
            "<p style='font-size:13px;color:#5b6477'>"
            + (
                "No removal set was searched for this answer."
                if not explained
                else "The removal search found no set within its budget."
            )
            + "</p>"
        )
    removal_table = (
        "<table class='removal'><tr><th>change</th><th>what it does</th></tr>"
        f"{removal_rows}</table>"
        if view.removals
        else toggles
    )
    b = view.boundary
    if b is not None:
        shown = f"{len(b.points):,} of {b.total:,}" if len(b.points) < b.total else f"{b.total:,}"
        cspace = (
            "<section class='wide'><h2>The traced boundary in C-space</h2>"
            f"<p style='font-size:13px;color:#4a5263'>{shown} crossing points of the obstacle "
            "boundary, drawn over three joints (each scaled to its limits; choose them below). "
            "Coloured by the obstacle the robot touches there.</p>"
            "<div class='axes'>"
            + "".join(
                f"<label>{a}: <select class='joint-select' aria-label='joint on {a}'></select>"
                "</label>"
                for a in "xyz"
            )
            + "</div><canvas id='cspace'></canvas><div class='axes'>"
            + "".join("<span class='axis-label'></span>" for _ in range(3))
            + f"</div><div class='legend'>{_boundary_legend(view)}</div></section>"
        )
    else:
        cspace = ""
    png = (
        "<section class='wide'><h2>C-space picture</h2><img class='plot' alt='C-space picture' "
        f"src='data:image/png;base64,{base64.b64encode(cspace_png).decode()}'></section>"
        if cspace_png
        else ""
    )
    verdict_class = "verdict-" + "".join(c for c in view.verdict if c.isalnum() or c == "_")
    head = headline({"verdict": view.verdict, "proof": {"proven": view.proven}})
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>nopath report: {e(view.problem)}</title>
<style>{_asset("report.css")}</style></head>
<body>
<header><h1><span>{e(view.problem)}</span>: <span class="{verdict_class}">{e(head)}</span></h1>
<p>Drag to orbit, scroll to zoom, hover a solid for its name.</p></header>
<main>
<section class="view">
<canvas id="scene"></canvas>
<div class="controls"><button id="play" type="button">▶ play</button>
<input id="timeline" type="range" min="0" max="1" step="1" value="0" aria-label="timeline"></div>
<div id="frame-label"></div>
<p id="motion-label"></p>
</section>
<aside>
<table>{panel}</table>
<h2>Removal sets</h2>
<div id="removals">{toggles}</div>
<div id="hidden-list"></div>
<h2>Legend</h2>
<div class="legend">{_legend(view)}</div>
</aside>
</main>
{cspace}
<section class="wide"><h2>Removal table</h2>{removal_table}</section>
<section class="wide"><h2>The certificate</h2><pre>{e(view.text)}</pre></section>
{png}
<footer>Every statement is about the stated collision model: the robot's collision geometry and
the obstacles as given. Written by nopath.</footer>
<div id="tooltip"></div>
<script type="application/json" id="nopath-data">{data}</script>
<script>{_asset("report.js")}</script>
</body></html>
"""


def write_report(path, view: ViewData, **kwargs) -> Path:
    """Write :func:`report_html` to ``path`` (a temporary file beside it, then renamed, so a
    half-written report never looks complete). Returns the path."""
    p = Path(path)
    text = report_html(view, **kwargs)
    with atomic_path(p) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return p
