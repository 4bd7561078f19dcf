"""Write the mesh files of the example mesh arm (``examples/mesh_arm/meshes``).

The arm's links are small tessellated solids (a few hundred vertices each), generated here with
NumPy and written as binary STL, and one as OBJ, so that the example and its tests exercise the
mesh path (trimesh loading, ``package://`` resolution, convex hulls) on files the repository
owns. Run from the repository root::

    python tools/make_mesh_arm.py

The files are deterministic (same bytes on every run); the URDF and scenario beside them are
written by hand.
"""

from __future__ import annotations

import itertools
import struct
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "examples" / "mesh_arm" / "meshes"


def rod(radius: float, length: float, n_around: int = 24, n_cap: int = 6):
    """A rod along local +x from 0 to ``length`` with hemispherical ends (a tessellated
    capsule): (vertices, triangles)."""
    rings = []
    # left cap (x <= 0), the cylinder, the right cap (x >= length)
    for k in range(n_cap, 0, -1):
        a = 0.5 * np.pi * k / n_cap
        rings.append((-radius * np.sin(a), radius * np.cos(a)))
    rings.append((0.0, radius))
    rings.append((length, radius))
    for k in range(1, n_cap + 1):
        a = 0.5 * np.pi * k / n_cap
        rings.append((length + radius * np.sin(a), radius * np.cos(a)))
    verts = []
    ring_ids = []
    for x, r in rings:
        if r < 1e-12:
            ring_ids.append([len(verts)])
            verts.append((x, 0.0, 0.0))
            continue
        ids = []
        for i in range(n_around):
            t = 2 * np.pi * i / n_around
            ids.append(len(verts))
            verts.append((x, r * np.cos(t), r * np.sin(t)))
        ring_ids.append(ids)
    tris = []
    for a, b in itertools.pairwise(ring_ids):
        if len(a) == 1:
            tris += [(a[0], b[(i + 1) % len(b)], b[i]) for i in range(len(b))]
        elif len(b) == 1:
            tris += [(a[i], a[(i + 1) % len(a)], b[0]) for i in range(len(a))]
        else:
            n = len(a)
            for i in range(n):
                j = (i + 1) % n
                tris += [(a[i], a[j], b[j]), (a[i], b[j], b[i])]
    return np.array(verts), np.array(tris)


def frustum(r_bottom: float, r_top: float, height: float, n_around: int = 32):
    """A closed truncated cone on z = 0..height: (vertices, triangles)."""
    verts = [(0.0, 0.0, 0.0), (0.0, 0.0, height)]
    for z, r in ((0.0, r_bottom), (height, r_top)):
        for i in range(n_around):
            t = 2 * np.pi * i / n_around
            verts.append((r * np.cos(t), r * np.sin(t), z))
    tris = []
    for i in range(n_around):
        j = (i + 1) % n_around
        b0, b1, t0, t1 = 2 + i, 2 + j, 2 + n_around + i, 2 + n_around + j
        tris += [(0, b1, b0), (1, t0, t1), (b0, b1, t1), (b0, t1, t0)]
    return np.array(verts), np.array(tris)


def box(lo, hi):
    """An axis-aligned box from corner ``lo`` to ``hi``: (vertices, triangles)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    v = np.array([[hi[0] if i & 1 else lo[0], hi[1] if i & 2 else lo[1], hi[2] if i & 4 else lo[2]]
                  for i in range(8)])  # fmt: skip
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    tris = [t for a, b, c, d in faces for t in ((a, b, c), (a, c, d))]
    return v, np.array(tris)


def merge(*parts):
    """Several shells in one mesh."""
    verts, tris, n = [], [], 0
    for v, t in parts:
        verts.append(v)
        tris.append(t + n)
        n += len(v)
    return np.concatenate(verts), np.concatenate(tris)


def gripper():
    """A U-shaped gripper along +x: a palm plate and two fingers (not convex: its hull is the
    solid block around it)."""
    palm = box([0.0, -0.06, -0.025], [0.02, 0.06, 0.025])
    left = box([0.02, 0.04, -0.02], [0.11, 0.06, 0.02])
    right = box([0.02, -0.06, -0.02], [0.11, -0.04, 0.02])
    return merge(palm, left, right)


def write_stl(path: Path, verts: np.ndarray, tris: np.ndarray) -> None:
    data = bytearray(b"nopath example mesh".ljust(80, b" "))
    data += struct.pack("<I", len(tris))
    for a, b, c in tris:
        p, q, r = verts[a], verts[b], verts[c]
        n = np.cross(q - p, r - p)
        n = n / (np.linalg.norm(n) or 1.0)
        data += struct.pack("<12fH", *n, *p, *q, *r, 0)
    path.write_bytes(bytes(data))


def write_obj(path: Path, verts: np.ndarray, tris: np.ndarray) -> None:
    lines = ["# nopath example mesh"]
    lines += [f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in verts]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in tris]
    path.write_text("\n".join(lines) + "\n")


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    write_stl(OUT / "pedestal.stl", *frustum(0.09, 0.06, 0.45))
    write_stl(OUT / "upper_arm.stl", *rod(0.035, 0.5))
    write_obj(OUT / "forearm.obj", *rod(0.025, 0.3, n_around=20, n_cap=5))
    write_stl(OUT / "gripper.stl", *gripper())
    for p in sorted(OUT.iterdir()):
        print(f"{p.relative_to(OUT.parents[2])}: {p.stat().st_size} bytes")  # noqa: T201


if __name__ == "__main__":
    main()
