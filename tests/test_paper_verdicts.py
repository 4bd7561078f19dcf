"""The 4-DOF paper scenarios: the certificate against the dense-lattice flood fill.

Both answers are computed here, at the same resolution and lattice offset; nothing is stored.
The flood fill (``nopath.grid``) evaluates every lattice vertex in the joint-limit box and
connects free vertices along lattice edges; it shares the lattice with the tracer but not the
tracing, seeding or parity logic, so agreement is a cross-check of those.
"""

from __future__ import annotations

import pytest

import nopath
from nopath.certificate import CertifyConfig
from nopath.errors import InputError
from nopath.grid import grid_connectivity

FOUR_DOF = ["4dof-link2", "4dof-link3", "shoulder-joint", "scara-small", "scara-big"]


@pytest.mark.parametrize("name", FOUR_DOF)
def test_certificate_agrees_with_dense_lattice(name):
    if name not in nopath.builtin_names():
        pytest.skip(f"{name} is not a built-in scenario")
    sc = nopath.load_scenario(name)
    assert sc.dof == 4
    cert = nopath.certify(sc, resolution=0.1, seed=0, config=CertifyConfig(witness_time=0))
    assert cert.verdict in ("infeasible", "not_separated"), cert.to_dict()
    try:
        grid = grid_connectivity(sc, resolution=0.1, seed=0)
    except InputError as exc:
        # e.g. every vertex of the goal's simplex is in collision: the grid cannot answer
        pytest.skip(f"dense lattice cannot answer for {name}: {exc}")
    assert grid.connected == (cert.verdict != "infeasible"), (
        f"{name}: certificate {cert.verdict}, dense lattice connected={grid.connected}"
    )
    if cert.verdict == "infeasible":
        assert cert.culprits and set(cert.culprits) <= set(sc.scene.names)
