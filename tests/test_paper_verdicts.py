"""The 4-DOF paper scenarios: the certificate against the dense-lattice flood fill.

Both answers are computed here, at the same resolution and lattice offset; nothing is stored.
The flood fill (``nopath.evidence.grid``) evaluates every lattice vertex of a box and connects free
vertices along lattice edges; it shares the lattice with the tracer but not the tracing,
seeding or parity logic, so agreement is a cross-check of those. It is run on the very domain
the certificate traces: the joint-limit box grown by one simplex diameter, with the signed
distance evaluated at the nearest point of the joint-limit box (``CertifyConfig.domain_margin``).
On that domain the two discretisations answer the same question and must agree.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import nopath
from nopath.certificate import CertifyConfig
from nopath.errors import InputError
from nopath.evidence.grid import grid_connectivity

FOUR_DOF = ["4dof-link2", "4dof-link3", "shoulder-joint", "scara-small", "scara-big"]


@pytest.mark.parametrize("name", FOUR_DOF)
def test_certificate_agrees_with_dense_lattice(name):
    if name not in nopath.builtin_names():
        pytest.skip(f"{name} is not a built-in scenario")
    sc = nopath.load_scenario(name)
    assert sc.dof == 4
    cert = nopath.certify(sc, resolution=0.1, seed=0, config=CertifyConfig(witness_time=0))
    assert cert.verdict in ("infeasible", "not_separated"), cert.to_dict()
    lo, hi = sc.lower, sc.upper
    d = sc.dof
    m = (d + 1) // 2
    margin = 0.1 * math.sqrt(2.0 * m * (d + 1 - m) / (d + 1)) * 1.0001

    def clamped(Q):
        return sc.sdf(np.clip(Q, lo, hi))

    try:
        grid = grid_connectivity(
            clamped,
            resolution=0.1,
            seed=0,
            lower=lo - margin,
            upper=hi + margin,
            start=sc.start,
            goal=sc.goal,
        )
    except InputError as exc:
        # e.g. every vertex of the goal's simplex is in collision: the grid cannot answer
        pytest.skip(f"dense lattice cannot answer for {name}: {exc}")
    assert grid.connected == (cert.verdict != "infeasible"), (
        f"{name}: certificate {cert.verdict}, dense lattice connected={grid.connected}"
    )
    if cert.verdict == "infeasible":
        obstacles = [c for c in cert.culprits if not c.startswith("limit:")]
        limits = {c.split(":")[1] for c in cert.culprits if c.startswith("limit:")}
        assert obstacles and set(obstacles) <= set(sc.scene.names)
        assert limits <= set(sc.robot.joint_names)
