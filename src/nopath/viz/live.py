"""``nopath view``: the live 3-D view of an answer in the browser, built on viser (the ``view``
extra, imported when a view starts).

:class:`LiveView` serves the :class:`~nopath.viz.scene3d.ViewData` of one answer on a local port:
the robot's collision solids at the timeline's frame (solid) and at the goal (ghosted), every
obstacle (culprits red, the others grey) with its name as a label and on click, a timeline
with a play button, each removal set as a toggle that hides its obstacles and plays its
verified path, the traced boundary as a point cloud over any three joints (placed beside the
workspace, in a cube scaled to the joint limits), and a panel with the verdict, resolution,
guarantee and timings.
"""

from __future__ import annotations

import contextlib
import io
import socket
import threading
import time

import numpy as np

from nopath._optional import require
from nopath.errors import InputError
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


def _rgb255(c) -> tuple[int, int, int]:
    return tuple(round(255 * v) for v in c)  # type: ignore[return-value]


def check_port(host: str, port: int) -> None:
    """Raise InputError unless ``port`` can be bound on ``host`` (viser would quietly take the
    next free port instead, and the printed URL would be wrong)."""
    if not 0 <= int(port) <= 65535:
        raise InputError(f"--port must be 0..65535, got {port}")
    if int(port) == 0:
        return
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, int(port)))
        except OSError as exc:
            raise InputError(
                f"port {port} on {host} is in use or not allowed ({exc.strerror or exc}); "
                "give another with --port (0 picks a free one)"
            ) from exc


def free_port(host: str = "127.0.0.1") -> int:
    """A port that was free on ``host`` a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def _wxyz(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    m = np.asarray(R, dtype=np.float64)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * np.sqrt(tr + 1.0)
        q = [0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = [(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s]
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = [(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = [(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s]
    q = np.array(q)
    return q / np.linalg.norm(q)


class LiveView:
    """A running viser server showing one answer (stop it with :meth:`stop`).

    Args:
        view: from :func:`nopath.viz.scene3d.build_view`.
        host: interface to serve on (default loopback only).
        port: port (0: a free one); one in use is an :class:`InputError`.

    Raises:
        InputError: viser missing (``pip install 'nopath[view]'``), or the port in use.
    """

    def __init__(self, view: ViewData, host: str = "127.0.0.1", port: int = 8080) -> None:
        viser = require("viser", "view", "the live 3-D view")
        check_port(host, port)
        if port == 0:
            port = free_port(host)
        self.view = view
        with contextlib.redirect_stdout(io.StringIO()):  # viser prints a banner; we say the URL
            self.server = viser.ViserServer(
                host=host, port=int(port), verbose=False, label=f"nopath: {view.problem}"
            )
        self.host = host
        self.state = {"frame": 0, "motion": 0, "removal": -1}
        self._playing = threading.Event()
        self._lock = threading.Lock()
        self._build()
        self._player = threading.Thread(target=self._play_loop, daemon=True)
        self._player.start()

    # ------------------------------------------------------------------------------ public

    @property
    def url(self) -> str:
        """Where the view is served."""
        host = "localhost" if self.host in ("0.0.0.0", "::") else self.host
        return f"http://{host}:{self.server.get_port()}"

    def set_frame(self, k: int) -> None:
        """Show frame ``k`` of the current motion (the timeline follows)."""
        self.timeline.value = int(k)

    def set_removal(self, i: int) -> None:
        """Hide removal set ``i``'s obstacles and play its path (-1: show every obstacle)."""
        for j, box in enumerate(self.toggles):
            box.value = j == i
        self._select_removal(i)

    def hidden(self) -> list[str]:
        """Names of the scene's obstacles hidden now."""
        return [
            s.name
            for s, h in zip(self.view.obstacles, self.obstacle_nodes, strict=True)
            if not h.visible and s.role != "changed"
        ]

    def shown(self) -> list[str]:
        """Names of the changed obstacles (a how-much change) drawn now."""
        return [
            s.name
            for s, h in zip(self.view.obstacles, self.obstacle_nodes, strict=True)
            if h.visible and s.role == "changed"
        ]

    def stop(self) -> None:
        """Stop serving."""
        self._playing.clear()
        self.server.stop()

    # ----------------------------------------------------------------------------- building

    def _build(self) -> None:
        v, scene, gui = self.view, self.server.scene, self.server.gui
        scene.set_up_direction("+z")
        self.obstacle_nodes, self.labels = [], []
        for i, s in enumerate(v.obstacles):
            culprit = s.role == "culprit"
            rgb = CHANGED_RGB if s.role == "changed" else CULPRIT_RGB if culprit else OBSTACLE_RGB
            node = scene.add_mesh_simple(
                f"/obstacles/{i}",
                s.mesh.vertices.astype(np.float32),
                s.mesh.triangles.astype(np.uint32),
                color=_rgb255(rgb),
                opacity=0.8 if culprit else 0.6 if s.role == "changed" else 0.55,
                side="double",
                cast_shadow=False,
                receive_shadow=False,
            )
            node.on_click(self._clicked(s.name, "culprit" if culprit else s.role))
            self.obstacle_nodes.append(node)
            centre = s.mesh.vertices.mean(axis=0) if len(s.mesh.vertices) else np.zeros(3)
            self.labels.append(
                scene.add_label(
                    f"/labels/{i}", s.name + (" (culprit)" if culprit else ""), position=centre
                )
            )
            if s.role == "changed":  # drawn while its change is selected
                node.visible = self.labels[-1].visible = False
        self.robot_nodes = []
        for i, s in enumerate(v.robot):
            for where, poses, opacity in (
                ("goal", v.goal_poses, GHOST_OPACITY),
                ("robot", v.start_poses, None),
            ):
                node = scene.add_mesh_simple(
                    f"/{where}/{i}",
                    s.mesh.vertices.astype(np.float32),
                    s.mesh.triangles.astype(np.uint32),
                    color=_rgb255(ROBOT_RGB),
                    opacity=opacity,
                    side="double",
                    wxyz=_wxyz(poses[i][:3, :3]),
                    position=poses[i][:3, 3],
                )
                if where == "robot":
                    self.robot_nodes.append(node)
                node.on_click(self._clicked(s.name, f"robot ({where})"))

        with gui.add_folder("Answer"):
            rows = "\n".join(f"| {k} | {val} |" for k, val in v.panel.items() if k != "verdict")
            self.panel = gui.add_markdown(
                f"**{v.problem}: {v.panel.get('verdict', v.verdict)}**\n\n| | |\n|---|---|\n{rows}"
            )
            self.clicked = gui.add_markdown("Click a solid for its name.")
        with gui.add_folder("Motion"):
            m = v.motions[0]
            self.motion_label = gui.add_markdown(self._motion_text(0))
            self.timeline = gui.add_slider(
                "timeline", min=0, max=len(m.configs) - 1, step=1, initial_value=0
            )
            self.timeline.on_update(lambda _: self._show_frame(int(self.timeline.value)))
            self.play = gui.add_button("play / pause")
            self.play.on_click(lambda _: self._toggle_play())
        with gui.add_folder("Removal sets"):
            self.toggles = []
            if not v.removals:
                gui.add_markdown("No removal set searched or found.")
            for i, r in enumerate(v.removals):
                box = gui.add_checkbox(r.action, initial_value=False, hint=r.words)
                box.on_update(self._toggled(i))
                self.toggles.append(box)
                gui.add_markdown(f"{' + '.join(r.removed)}: {r.words}")
        with gui.add_folder("Show"):
            names = gui.add_checkbox("obstacle names", initial_value=True)

            def _names(_):
                for lab in self.labels:
                    lab.visible = bool(names.value)

            names.on_update(_names)
        self._build_cspace()
        self._aim_camera()
        self._show_frame(0)

    def _aim_camera(self) -> None:
        """Look at the workspace (and the C-space cube beside it) from the front-left, above."""
        lo, hi = self.view.bounds
        if self.cloud is not None:
            hi = np.maximum(hi, self.cube_origin + self.cube_half)
            lo = np.minimum(lo, self.cube_origin - self.cube_half)
        centre = (lo + hi) / 2
        r = float(max(np.linalg.norm(hi - lo) / 2, 0.3))
        cam = self.server.initial_camera
        cam.look_at = tuple(centre)
        cam.position = tuple(centre + r * np.array([-0.6, -1.5, 0.8]))

    def _build_cspace(self) -> None:
        v, scene, gui = self.view, self.server.scene, self.server.gui
        self.cloud = None
        self.cspace_on = True
        self.cspace_nodes: dict = {}
        b = v.boundary
        if b is None or not len(b.points):
            return
        lo, hi = v.bounds
        size = float(max(np.max(hi - lo), 0.3)) * 0.5
        self.cube_origin = np.array(
            [hi[0] + 1.4 * size, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2 + 0.2 * size]
        )
        self.cube_half = size
        self.cspace_joints = list(b.joints)
        colors = np.empty((len(b.points), 3))
        for k in range(len(b.points)):
            colors[k] = (
                PALETTE[max(int(b.obstacle[k]), 0) % len(PALETTE)]
                if b.separating[k]
                else OTHER_POINT_RGB
            )
        self.cloud_colors = (colors * 255).astype(np.uint8)
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
        edges = [(a, b2) for a in range(8) for b2 in range(a + 1, 8) if bin(a ^ b2).count("1") == 1]
        segs = np.array([[corners[a], corners[b2]] for a, b2 in edges]) * size + self.cube_origin
        self._keep(
            "box",
            scene.add_line_segments(
                "/cspace/box", segs, colors=(120, 120, 120), thickness=1.0, thickness_units="screen"
            ),
        )
        self._keep(
            "title",
            scene.add_label(
                "/cspace/title",
                "C-space: traced boundary",
                position=self.cube_origin + np.array([0.0, 0.0, 1.15 * size]),
            ),
        )
        with gui.add_folder("C-space view"):
            gui.add_markdown(
                f"{len(b.points):,} of {b.total:,} boundary points, over three joints "
                "(each scaled to its limits); coloured by obstacle, grey: not separating."
            )
            opts = [f"q{j} {n}" for j, n in enumerate(v.joint_names)]
            self.axis_menus = []
            for k, axis in enumerate("xyz"):
                menu = gui.add_dropdown(
                    f"{axis} axis", options=opts, initial_value=opts[self.cspace_joints[k]]
                )
                menu.on_update(self._axis_changed(k, menu, opts))
                self.axis_menus.append(menu)
            show = gui.add_checkbox("show C-space", initial_value=True)
            show.on_update(lambda _: self._cspace_visible(bool(show.value)))
        self._draw_cloud()

    def _cube(self, Q: np.ndarray) -> np.ndarray:
        v = self.view
        J = self.cspace_joints
        lo, hi = v.lower[J], v.upper[J]
        span = np.where(hi > lo, hi - lo, 1.0)
        return ((np.atleast_2d(Q)[:, J] - lo) / span * 2 - 1) * self.cube_half + self.cube_origin

    def _draw_cloud(self) -> None:
        v, scene = self.view, self.server.scene
        pts = self._cube(v.boundary.points).astype(np.float32)
        self.cloud = self._keep(
            "points",
            scene.add_point_cloud(
                "/cspace/points",
                pts,
                self.cloud_colors,
                point_size=0.008 * self.cube_half,
                point_shape="circle",
            ),
        )
        ends = self._cube(np.stack([v.start, v.goal]))
        self._keep(
            "segment",
            scene.add_line_segments(
                "/cspace/segment",
                ends[None],
                colors=(20, 20, 20),
                thickness=2.0,
                thickness_units="screen",
            ),
        )
        r = 0.035 * self.cube_half
        self._keep(
            "start",
            scene.add_icosphere("/cspace/start", radius=r, color=(50, 200, 50), position=ends[0]),
        )
        self._keep(
            "goal",
            scene.add_icosphere("/cspace/goal", radius=r, color=(240, 190, 10), position=ends[1]),
        )
        self._draw_cspace_motion()

    def _draw_cspace_motion(self) -> None:
        if self.cloud is None:
            return
        m = self.view.motions[self.state["motion"]]
        P = self._cube(m.configs)
        segs = np.stack([P[:-1], P[1:]], axis=1)
        self._keep(
            "motion",
            self.server.scene.add_line_segments(
                "/cspace/motion",
                segs,
                colors=(40, 40, 160),
                thickness=1.5,
                thickness_units="screen",
            ),
        )
        k = min(self.state["frame"], len(m.configs) - 1)
        self._keep(
            "now",
            self.server.scene.add_icosphere(
                "/cspace/now", radius=0.03 * self.cube_half, color=(20, 20, 20), position=P[k]
            ),
        )

    def _cspace_visible(self, on: bool) -> None:
        self.cspace_on = on
        for node in self.cspace_nodes.values():
            node.visible = on

    def _keep(self, name: str, node):
        """Remember a node of the C-space view (its visibility follows 'show C-space')."""
        node.visible = self.cspace_on
        self.cspace_nodes[name] = node
        return node

    # ------------------------------------------------------------------------------ events

    def _clicked(self, name: str, role: str):
        def cb(_event) -> None:
            self.clicked.content = f"Clicked: **{name}** ({role})"

        return cb

    def _toggled(self, i: int):
        def cb(_event) -> None:
            box = self.toggles[i]
            if box.value:
                for j, other in enumerate(self.toggles):
                    if j != i and other.value:
                        other.value = False
                self._select_removal(i)
            elif self.state["removal"] == i:
                self._select_removal(-1)

        return cb

    def _axis_changed(self, k: int, menu, opts):
        def cb(_event) -> None:
            self.cspace_joints[k] = opts.index(menu.value)
            self._draw_cloud()

        return cb

    def _select_removal(self, i: int) -> None:
        v = self.view
        self.state["removal"] = i
        hide = set(v.removals[i].removed) if i >= 0 else set()
        shown = set(v.removals[i].shown) if i >= 0 else set()
        for s, node, lab in zip(v.obstacles, self.obstacle_nodes, self.labels, strict=True):
            on = s.name in shown if s.role == "changed" else s.name not in hide
            node.visible = lab.visible = on
        motion = v.removals[i].motion if i >= 0 and v.removals[i].motion >= 0 else 0
        self.state["motion"] = motion
        m = v.motions[motion]
        self.timeline.max = len(m.configs) - 1
        self.motion_label.content = self._motion_text(motion)
        self.timeline.value = 0
        self._show_frame(0)
        self._draw_cspace_motion()

    def _motion_text(self, k: int) -> str:
        m = self.view.motions[k]
        return ("⚠ " if m.collides else "") + m.label

    def _show_frame(self, k: int) -> None:
        with self._lock:
            m = self.view.motions[self.state["motion"]]
            k = max(0, min(int(k), len(m.configs) - 1))
            self.state["frame"] = k
            with self.server.atomic():
                for i, node in enumerate(self.robot_nodes):
                    T = m.poses[k, i]
                    node.wxyz = _wxyz(T[:3, :3])
                    node.position = T[:3, 3]
            if self.cloud is not None:
                self.cspace_nodes["now"].position = self._cube(m.configs[k : k + 1])[0]

    def _toggle_play(self) -> None:
        if self._playing.is_set():
            self._playing.clear()
        else:
            self._playing.set()

    def _play_loop(self) -> None:
        while True:
            self._playing.wait()
            m = self.view.motions[self.state["motion"]]
            k = (self.state["frame"] + 1) % len(m.configs)
            self.timeline.value = k
            time.sleep(0.06)
