"""SVM-manifold proof (nopath.evidence.svm): proves analytic infeasible cases, never a feasible one.

Known answers by construction: a closed shell or a wall across the box separates its two sides;
a wide hole or window reconnects them.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from nopath.errors import InputError
from nopath.evidence.svm import SKLEARN_MISSING, SVMConfig, SVMResult, svm_proof, svm_proof_function

requires_sklearn = pytest.mark.skipif(
    importlib.util.find_spec("sklearn") is None,
    reason="scikit-learn is not installed (nopath[svm])",
)

OPEN = Path(__file__).parent / "data" / "plan_planar_open.yaml"
RES = {2: 0.05, 3: 0.1}


def shell(X):
    return np.abs(np.linalg.norm(X, axis=1) - 0.6) - 0.1


def shell_with_hole(X):
    base = np.abs(np.linalg.norm(X, axis=1) - 0.6) - 0.1
    return np.maximum(base, np.where(X[:, 0] > 0, 0.3 - np.linalg.norm(X[:, 1:], axis=1), -np.inf))


def wall(X):
    return np.abs(X[:, 0]) - 0.1


def wall_with_window(X):
    return np.maximum(np.abs(X[:, 0]) - 0.1, 0.35 - np.linalg.norm(X[:, 1:], axis=1))


def _ends(d, kind):
    s, g = np.zeros(d), np.zeros(d)
    if kind == "shell":
        g[0] = 0.9
    else:
        s[0], g[0] = -0.6, 0.6
        s[1] = g[1] = 0.7  # off the window's axis: the straight segment hits the wall
    return s, g


@requires_sklearn
@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize(("fn", "kind"), [(shell, "shell"), (wall, "wall")])
def test_proves_infeasible_analytic(d, fn, kind):
    s, g = _ends(d, kind)
    res = svm_proof_function(
        fn, -np.ones(d), np.ones(d), s, g, 1.0, resolution=RES[d], time=20.0, seed=0
    )
    assert isinstance(res, SVMResult)
    assert res.proved, f"{fn.__name__}, d={d}: {res.reason}"
    assert res.iterations >= 1 and res.edges > 0 and res.failing == 0
    assert not res.path_found


@requires_sklearn
@pytest.mark.parametrize("d", [2, 3])
@pytest.mark.parametrize(("fn", "kind"), [(shell_with_hole, "shell"), (wall_with_window, "wall")])
def test_never_proves_feasible_analytic(d, fn, kind):
    s, g = _ends(d, kind)
    res = svm_proof_function(
        fn, -np.ones(d), np.ones(d), s, g, 1.0, resolution=RES[d], time=5.0, seed=0
    )
    assert not res.proved, res.reason
    # A starved roadmap cannot join start and goal; the facet check must still refuse the
    # surface, which has to pass through the free hole/window.
    starved = SVMConfig(samples=5, neighbours=1, max_added=5)
    res = svm_proof_function(
        fn, -np.ones(d), np.ones(d), s, g, 1.0, resolution=RES[d], time=2.0, config=starved
    )
    assert not res.proved, res.reason
    assert res.time >= 2.0 or res.path_found


@requires_sklearn
def test_facet_margin_is_enforced():
    s, g = _ends(2, "shell")
    # The shell is 0.2 thick: no point has sdf <= -0.5, so no surface can pass.
    res = svm_proof_function(
        shell,
        -np.ones(2),
        np.ones(2),
        s,
        g,
        1.0,
        resolution=0.05,
        time=1.5,
        config=SVMConfig(facet_margin=0.5),
    )
    assert not res.proved and res.failing > 0


@requires_sklearn
def test_planar_scenarios():
    res = svm_proof("planar-2dof", resolution=0.1, time=30.0, seed=0)
    assert res.proved, res.reason
    res = svm_proof(OPEN, resolution=0.1, time=10.0, seed=0)
    assert not res.proved and res.path_found


def test_missing_sklearn_gives_a_clear_message(monkeypatch):
    for mod in [m for m in sys.modules if m == "sklearn" or m.startswith("sklearn.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "sklearn", None)
    with pytest.raises(InputError) as exc:
        svm_proof("planar-2dof", time=1.0)
    assert str(exc.value) == SKLEARN_MISSING
    assert "pip install 'nopath[svm]'" in str(exc.value)


def test_bad_arguments():
    with pytest.raises(InputError, match="time"):
        svm_proof("planar-2dof", time=-1)
    with pytest.raises(InputError, match="gamma"):
        SVMConfig(gamma=0)
