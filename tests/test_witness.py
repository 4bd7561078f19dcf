"""The witness path inside ``certify``: a validated path makes the verdict ``feasible``."""

from __future__ import annotations

import importlib.util
import itertools
from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath.certificate import CertifyConfig, certify_function
from nopath.notes import codes

pytest.importorskip("ompl")

DATA = Path(__file__).parent / "data"


def _narrow_channel(X):
    """A wall |x0| <= 0.15 across the box, pierced by a channel 0.03 wide at x1 = 0.5."""
    v = np.maximum(np.abs(X[:, 0]) - 0.15, 0.015 - np.abs(X[:, 1] - 0.5))
    return v, np.zeros(len(X), dtype=np.int64)


def test_feasible_variant_gives_feasible_with_path():
    sc = nopath.load_scenario(DATA / "plan_planar_open.yaml")
    cert = nopath.certify(sc)
    assert cert.verdict == "feasible", cert.to_dict()
    assert cert.culprits == []
    path = np.asarray(cert.path)
    assert np.allclose(path[0], sc.start) and np.allclose(path[-1], sc.goal)
    # independent re-check of the reported path on a fine uniform subdivision
    fine = np.concatenate(
        [a + np.linspace(0, 1, 400)[:, None] * (b - a) for a, b in itertools.pairwise(path)]
    )
    assert sc.sdf(fine)[0].min() > 0
    d = cert.to_dict()
    assert d["witness"]["found"] is True and d["path"] is not None


def test_passage_narrower_than_resolution_gives_feasible_with_explanation():
    cfg = CertifyConfig(witness_first=0.0, witness_time=5.0)
    cert = certify_function(
        _narrow_channel,
        [-1, -1],
        [1, 1],
        [-0.6, 0.0],
        [0.6, 0.0],
        resolution=0.1,
        rays=5,
        seed=0,
        lipschitz=1.0,
        obstacle_names=["wall"],
        config=cfg,
    )
    assert cert.traced_verdict == "infeasible", "the lattice should miss the 0.03 channel"
    assert cert.verdict == "feasible"
    assert "separated_but_path_exists" in codes(cert.notes)
    assert cert.path is not None
    # the path must go through the channel
    assert np.any(np.abs(np.asarray(cert.path)[:, 1] - 0.5) < 0.015)


def test_enclosed_goal_stays_infeasible():
    cert = nopath.certify("planar-2dof", config=CertifyConfig(witness_time=1.0))
    assert cert.verdict == "infeasible"
    assert cert.witness["ran"] and not cert.witness["found"]
    assert cert.path is None


def test_without_ompl_certify_says_no_witness_ran(monkeypatch):
    real = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util, "find_spec", lambda name, *a: None if name == "ompl" else real(name, *a)
    )
    cert = nopath.certify("planar-2dof")
    assert cert.verdict == "infeasible"
    assert cert.witness == {
        "ran": False,
        "reason": "not run: OMPL is not installed (pip install 'nopath[plan]')",
    }
    assert "witness_unavailable" in codes(cert.notes)


def test_witness_disabled():
    cert = nopath.certify("planar-2dof", config=CertifyConfig(witness_time=0))
    assert cert.witness["ran"] is False and "disabled" in cert.witness["reason"]
    assert cert.timings["witness"] == 0.0
