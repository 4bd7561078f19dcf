"""``resolution="auto"``: coarse to fine until a path or a proof (``certificate/refine.py``).

Oracles: exact signed distances of boxes in the plane (closed form, written in
``tests/test_proof.py``) and dense checks of the returned paths against them.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

import nopath
from nopath import CertifyConfig, Problem
from nopath.certificate.refine import certify_auto
from nopath.errors import InputError
from test_proof import box_sdf, slit_wall


def problem(boxes, start, goal, resolution=0.1):
    return Problem.from_function(
        lambda Q: box_sdf(Q, boxes),
        np.zeros(2),
        np.ones(2),
        start,
        goal,
        lipschitz=1.0,
        resolution=resolution,
        name="boxes",
    )


def test_a_wall_is_proven_at_the_coarsest_level_and_the_search_stops():
    prob = problem([((0.5, 0.5), (0.1, 0.6))], (0.1, 0.5), (0.9, 0.5))
    cert = nopath.certify(prob, resolution="auto", config=CertifyConfig(witness_time=0.5))
    assert cert.verdict == "infeasible" and cert.proof is not None and cert.proof.proven
    assert len(cert.refinement) == 1 and cert.refinement[0]["resolution"] == pytest.approx(0.2)
    assert any(n.code == "refined" for n in cert.notes)


def test_a_slit_ends_feasible_and_the_path_avoids_the_wall():
    pytest.importorskip("ompl")
    boxes = slit_wall(0.04)
    prob = problem(boxes, (0.1, 0.45), (0.9, 0.55))
    cert = certify_auto(prob, config=CertifyConfig(witness_time=2.0), time_budget=120)
    steps = cert.refinement
    lams = [s["resolution"] for s in steps]
    assert all(b == pytest.approx(a / 2) for a, b in itertools.pairwise(lams))
    assert not any(s["proven"] for s in steps), "a proof across an open slit"
    assert cert.verdict == "feasible", steps
    path = np.asarray(cert.path)
    pts = np.concatenate(
        [np.linspace(a, b, 2000) for a, b in itertools.pairwise(path)]
    )  # steps far below the slit's half width
    assert np.all(box_sdf(pts, boxes)[0] > 0)


def test_a_thin_wall_is_proven_after_refining():
    # a wall 0.04 thick across the whole box (every path from x = 0.1 to x = 0.9 crosses it):
    # invisible to the coarse lattices, separated and then proven on finer ones
    prob = problem([((0.5, 0.5), (0.02, 0.6))], (0.1, 0.5), (0.9, 0.5))
    cert = certify_auto(prob, config=CertifyConfig(witness_time=0), time_budget=60)
    steps = cert.refinement
    lams = [s["resolution"] for s in steps]
    assert lams[0] == pytest.approx(0.2) and len(steps) >= 2
    assert all(b == pytest.approx(a / 2) for a, b in itertools.pairwise(lams))
    assert [s["proven"] for s in steps] == [False] * (len(steps) - 1) + [True]
    assert cert.verdict == "infeasible" and cert.proof.proven
    assert cert.resolution == pytest.approx(lams[-1])


def test_a_tiny_budget_ends_with_a_certificate_not_an_error():
    prob = problem([((0.5, 0.5), (0.1, 0.6))], (0.1, 0.5), (0.9, 0.5), resolution=0.02)
    cert = certify_auto(prob, config=CertifyConfig(witness_time=0), time_budget=1e-3)
    assert cert.verdict in ("infeasible", "not_separated", "unknown")
    assert len(cert.refinement) == 1


@pytest.mark.parametrize(
    "kw", [{"levels": 0}, {"levels": 1.5}, {"time_budget": 0}, {"start": -1.0}]
)
def test_bad_arguments_are_input_errors(kw):
    prob = problem([((0.5, 0.5), (0.1, 0.6))], (0.1, 0.5), (0.9, 0.5))
    with pytest.raises(InputError):
        certify_auto(prob, **kw)


def test_after_a_trace_that_separates_nothing_the_guided_search_finds_the_slit():
    pytest.importorskip("ompl")
    boxes = slit_wall(0.02)
    prob = problem(boxes, (0.1, 0.45), (0.9, 0.55), resolution=0.02)
    cfg = CertifyConfig(witness_first=0.0, witness_unresolved=10.0)
    cert = nopath.certify(prob, seed=0, config=cfg)
    assert cert.traced_verdict == "not_separated"
    assert cert.witness["guided"] is True and cert.witness["planner"] == "prm"
    assert cert.verdict == "feasible"
    path = np.asarray(cert.path)
    pts = np.concatenate([np.linspace(a, b, 4000) for a, b in itertools.pairwise(path)])
    assert np.all(box_sdf(pts, boxes)[0] > 0)  # the 1 cm slit, densely checked
    off = nopath.certify(
        prob, seed=0, config=CertifyConfig(witness_first=0.0, witness_unresolved=0)
    )
    assert off.verdict == "not_separated" and off.witness["ran"] is False
