"""The compiled motion walk (``nopath.evidence._walk``) that the witness planner checks motions
with.

Oracles: dense sampling of each motion with the model's plain signed distance (a motion the
certified walk passes has no sample in collision; one with a sample in collision never
passes), and the NumPy walk of the same rules (``_check_intervals``), which the dense re-check
of every reported path keeps using: both must decide every motion alike, on boxes, a
continuous joint (wrapped into the box), a mimic joint and a padded model.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath.evidence.paths import Wrap, _check_intervals, _Counter, motion_walker
from nopath.scenarios import load_scenario
from test_proof_models import _scenario

DATA = Path(__file__).resolve().parent / "data"


def _cases(tmp_path):
    return {
        "boxes": load_scenario("4dof-link2"),
        "continuous": load_scenario(DATA / "two_balls_circle.yaml"),
        "mimic": _scenario(tmp_path, "walk"),
        "padded": load_scenario("4dof-link2").with_clearance(0.03),
    }


@pytest.mark.parametrize("case", ["boxes", "continuous", "mimic", "padded"])
def test_compiled_walk_decides_every_motion_as_the_numpy_walk(tmp_path, case):
    sc = _cases(tmp_path)[case]
    prob = sc.problem()
    wrap = Wrap(prob.lower, prob.upper, prob.periodic)
    walker = motion_walker(prob.check_fn, wrap)
    assert walker is not None
    L = float(prob.lipschitz)
    rng = np.random.default_rng(1)
    span = prob.upper - prob.lower
    plain = wrap.fn(sc.sdf.sdf)
    seen = {True: 0, False: 0}
    starts = prob.lower + rng.random((2000, prob.dim)) * span
    starts = starts[prob.check_fn(starts)[0] > 0][:120]  # free starts: both answers occur
    for i, a in enumerate(starts):
        b = a + (rng.random(prob.dim) - 0.5) * span * (0.05 if i % 2 else 0.8)
        if not wrap.any:
            b = np.clip(b, prob.lower, prob.upper)
        accept = 0.0 if i % 3 else 0.02
        counter = _Counter(wrap.fn(prob.check_fn))
        ends = counter(np.stack([a, b]))
        ref = _check_intervals(
            counter, a[None], b[None], ends[:1], ends[1:], L, 1e-9, 10**6, accept
        )
        valid, vmin, count = walker(a, b, L, 1e-9, 10**6, accept)
        assert valid == ref.valid, (case, i, ref.reason)
        seen[valid] += 1
        if valid:
            assert vmin == pytest.approx(ref.min_value, rel=1e-9, abs=1e-12)
            if not wrap.any:
                assert count == counter.count
        t = np.linspace(0.0, 1.0, 801)[:, None]
        dense = plain(a + t * (b - a))[0]
        if valid and accept == 0.0:
            assert np.all(dense > 0), (case, i, float(dense.min()))
        if np.any(dense <= 0):
            assert not valid, (case, i)
    assert seen[True] >= 5 and seen[False] >= 5, seen


def test_free_is_the_sign_of_the_clearance_bound():
    prob = nopath.load_scenario("4dof-link2").problem()
    wrap = Wrap(prob.lower, prob.upper, prob.periodic)
    walker = motion_walker(prob.check_fn, wrap)
    Q = prob.lower + np.random.default_rng(2).random((300, prob.dim)) * (prob.upper - prob.lower)
    values = prob.check_fn(Q)[0]
    got = np.array([walker.free(q) for q in Q])
    assert got.tolist() == (values > 1e-12).tolist()
    assert 0 < got.sum() < len(got)


def test_other_functions_keep_the_numpy_walk():
    prob = nopath.load_scenario("4dof-link2").problem()
    wrap = Wrap(prob.lower, prob.upper, prob.periodic)
    assert motion_walker(lambda Q: prob.check_fn(Q), wrap) is None
    assert motion_walker(prob.fn, wrap) is None or prob.fn is prob.check_fn
