"""Witness planner (nopath.evidence): OMPL finds paths, the dense re-check proves or rejects them.

Oracles: scenarios whose feasibility is known by construction (planar-2dof is enclosed by two
disks; removing one frees it), analytic walls with and without a window, and an independent
fine sampling of every reported path.
"""

from __future__ import annotations

import importlib.util
import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.evidence import witness
from nopath.evidence.witness import (
    OMPL_MISSING,
    PLANNERS,
    PlanConfig,
    PlanResult,
    check_path,
    plan,
    plan_attempts,
    plan_function,
)
from nopath.scenarios import load_scenario

requires_ompl = pytest.mark.skipif(
    importlib.util.find_spec("ompl") is None, reason="OMPL is not installed (nopath[plan])"
)

DATA = Path(__file__).parent / "data"
OPEN = DATA / "plan_planar_open.yaml"


def _dense_free(fn, path, spacing=1e-3) -> float:
    """Smallest fn over an independent fine sampling of the piecewise-linear path."""
    path = np.asarray(path)
    pts = []
    for a, b in itertools.pairwise(path):
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / spacing)) + 1)
        pts.append(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a))
    out = fn(np.concatenate(pts))
    values = out[0] if isinstance(out, tuple) else out
    return float(np.min(values))


def _assert_valid_witness(res: PlanResult, fn, start, goal):
    assert res.found, f"no path: {res.reason}"
    assert res.reason is None
    assert res.path.dtype == np.float64 and res.path.shape[1] == len(start)
    np.testing.assert_array_equal(res.path[0], start, err_msg="path must start at the start")
    np.testing.assert_array_equal(res.path[-1], goal, err_msg="path must end at the goal")
    assert res.min_clearance_bound > 0, "a validated path has positive clearance"
    assert res.checked >= len(res.path), "every waypoint is checked"
    assert _dense_free(fn, res.path) > 0, "independent fine sampling found a collision"


# ---------------------------------------------------------------------- scenarios


@requires_ompl
@pytest.mark.parametrize("planner", sorted(PLANNERS))
def test_open_scenario_has_a_validated_path(planner):
    sc = load_scenario(OPEN)
    res = plan(sc, planner=planner, time=5.0, seed=0)
    assert res.planner == planner
    _assert_valid_witness(res, sc.sdf, sc.start, sc.goal)


@requires_ompl
def test_detour_path_in_open_scenario():
    """Straight segment blocked, detour exists: the path has intermediate waypoints."""
    sc = load_scenario(OPEN)
    start, goal = np.array([2.6, 0.8]), np.zeros(2)
    assert not check_path(sc.sdf, [start, goal], sc.sdf.lipschitz).valid
    res = plan_function(sc.sdf, sc.lower, sc.upper, start, goal, sc.sdf.lipschitz, time=5.0, seed=0)
    _assert_valid_witness(res, sc.sdf, start, goal)
    assert len(res.path) > 2


@requires_ompl
def test_enclosed_goal_has_no_path():
    res = plan("planar-2dof", planner="rrtconnect", time=1.0, seed=0)
    assert not res.found and res.path is None and res.min_clearance_bound is None
    assert "solution" in res.reason
    assert res.time >= 1.0


@requires_ompl
def test_same_seed_same_path():
    sc = load_scenario(OPEN)
    start, goal = np.array([2.6, 0.8]), np.zeros(2)
    runs = [
        plan_function(sc.sdf, sc.lower, sc.upper, start, goal, sc.sdf.lipschitz, time=5.0, seed=3)
        for _ in range(2)
    ]
    assert runs[0].found and runs[1].found
    np.testing.assert_array_equal(runs[0].path, runs[1].path, err_msg="rrtconnect not replayed")


# ---------------------------------------------------------------------- analytic


def wall(half=0.1):
    return lambda X: np.abs(X[:, 0]) - half


def wall_with_window(half=0.1, window=0.25):
    return lambda X: np.maximum(np.abs(X[:, 0]) - half, window - np.linalg.norm(X[:, 1:], axis=1))


@requires_ompl
@pytest.mark.parametrize("d", [2, 3, 4])
def test_window_found_wall_not(d):
    lo, hi = -np.ones(d), np.ones(d)
    start = np.zeros(d)
    start[0], start[1] = -0.5, 0.6
    goal = start.copy()
    goal[0] = 0.5
    res = plan_function(wall_with_window(), lo, hi, start, goal, 1.0, time=5.0, seed=0)
    _assert_valid_witness(res, wall_with_window(), start, goal)
    res = plan_function(wall(), lo, hi, start, goal, 1.0, time=0.3, seed=0)
    assert not res.found and res.path is None


# ---------------------------------------------------------------------- dense re-check


def test_recheck_rejects_a_path_that_clips_an_obstacle():
    fn = wall_with_window()
    # Both waypoints are free; the straight segment between them crosses the wall.
    path = [[-0.5, 0.6], [0.5, 0.6]]
    assert np.all(fn(np.array(path)) > 0)
    res = check_path(fn, path, lipschitz=1.0)
    assert not res.valid and "collision" in res.reason
    assert fn(res.witness[None])[0] <= 0, "the witness must be in collision"


def test_recheck_catches_an_obstacle_thinner_than_the_waypoint_spacing():
    fn = lambda X: np.abs(X[:, 0] - 0.123) - 1e-4  # noqa: E731
    res = check_path(fn, [[-1.0, 0.0], [1.0, 0.0]], lipschitz=1.0)
    assert not res.valid


def test_recheck_refuses_a_grazing_path():
    disk = lambda X: np.linalg.norm(X, axis=1) - 0.5  # noqa: E731
    # Tangent to the disk: sdf reaches 0 (or the certified step vanishes) — not validated.
    res = check_path(disk, [[-1.0, 0.5], [1.0, 0.5]], lipschitz=1.0)
    assert not res.valid
    # A clearance of 1e-6 is still provable; it just takes more checks.
    ok = check_path(disk, [[-1.0, 0.5 + 1e-6], [1.0, 0.5 + 1e-6]], lipschitz=1.0)
    assert ok.valid and ok.min_value > 0
    far = check_path(disk, [[-1.0, 0.6], [1.0, 0.6]], lipschitz=1.0)
    assert far.valid and far.checked < ok.checked


def test_recheck_budget_and_floor_fail_closed():
    disk = lambda X: np.linalg.norm(X, axis=1) - 0.5  # noqa: E731
    path = [[-1.0, 0.5 + 1e-6], [1.0, 0.5 + 1e-6]]
    assert not check_path(disk, path, 1.0, max_checks=50).valid
    assert not check_path(disk, path, 1.0, step_floor=1e-2).valid
    late = check_path(disk, [[-1.0, 0.9], [1.0, 0.9]], 1.0, deadline=time.perf_counter() - 1)
    assert not late.valid and late.reason == "the dense check ran out of time"
    assert check_path(disk, [[-1.0, 0.9], [1.0, 0.9]], 1.0, deadline=time.perf_counter() + 60).valid


@requires_ompl
def test_plan_result_path_of_the_planner_is_rechecked():
    """Whatever OMPL returns, `found` implies the re-check passed on the returned path."""
    sc = load_scenario(OPEN)
    res = plan(sc, time=5.0, seed=1, config=PlanConfig(simplify_rounds=0))
    assert res.found
    again = check_path(sc.sdf, res.path, sc.sdf.lipschitz)
    assert again.valid and again.checked == res.checked


# ---------------------------------------------------------------------- errors


def test_unknown_planner_lists_valid_names():
    with pytest.raises(InputError, match="valid planners: prm, rrt, rrtconnect"):
        plan("planar-2dof", planner="astar")


@requires_ompl
def test_start_in_collision():
    with pytest.raises(InputError, match="start is in collision"):
        plan_function(wall(), [-1, -1], [1, 1], [0.0, 0.0], [0.5, 0.0], 1.0, time=0.1)


def test_missing_ompl_gives_a_clear_message(monkeypatch):
    for mod in [m for m in sys.modules if m == "ompl" or m.startswith("ompl.")]:
        monkeypatch.delitem(sys.modules, mod)
    monkeypatch.setitem(sys.modules, "ompl", None)
    with pytest.raises(InputError) as exc:
        plan("planar-2dof", time=0.1)
    assert str(exc.value) == OMPL_MISSING
    assert "pip install 'nopath[plan]'" in str(exc.value)


def test_bad_arguments():
    with pytest.raises(InputError, match="time"):
        plan("planar-2dof", time=0)
    with pytest.raises(InputError, match="lipschitz"):
        plan_function(wall(), [-1, -1], [1, 1], [-0.5, 0], [0.5, 0], -1.0)
    with pytest.raises(InputError, match="path"):
        check_path(wall(), np.zeros((0, 2)), 1.0)


def test_open_scenario_mirrors_the_builtin():
    """plan_planar_open.yaml must stay planar-2dof with disk_upper removed."""
    import yaml

    from nopath.scenarios import SCENARIO_DIR

    builtin = yaml.safe_load((SCENARIO_DIR / "planar-2dof.yaml").read_text())
    mine = yaml.safe_load(OPEN.read_text())
    for key in ("start", "goal", "resolution", "rays"):
        assert mine[key] == builtin[key], f"{key} differs from planar-2dof"
    assert mine["robot"]["geometry"] == builtin["robot"]["geometry"]
    # same robot file (compared by content: the package may be installed elsewhere)
    assert (OPEN.parent / mine["robot"]["urdf"]).read_bytes() == (
        SCENARIO_DIR / builtin["robot"]["urdf"]
    ).read_bytes()
    expected = [o for o in builtin["scene"]["obstacles"] if o["name"] != "disk_upper"]
    assert mine["scene"]["obstacles"] == expected


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"hints": np.zeros(3)}, "hints must be a finite"),
        ({"hints": np.full((2, 2), np.nan)}, "hints must be a finite"),
        ({"hints": "x"}, "hints must be a"),
        ({"hint_sigma": 0.0}, "hint_sigma"),
        ({"simplify_rounds": -1}, "simplify_rounds"),
    ],
)
def test_bad_hint_options_are_input_errors(kw, message):
    with pytest.raises(InputError, match=message):
        PlanConfig(**kw)


def test_hints_of_the_wrong_dimension_are_refused():
    prob = load_scenario("planar-2dof").problem()
    with pytest.raises(InputError, match="coordinates"):
        plan(prob, time=0.1, config=PlanConfig(hints=np.zeros((4, 3))))


# ---------------------------------------------------------------------- sampled motions, restarts


@requires_ompl
def test_sampled_motions_never_make_a_path_through_a_thin_wall():
    """A wall 4 mm thick closes the box (the oracle: |x0| <= 0.002 is closed-form and spans
    every x1), and the planner samples motions 5 cm apart: it steps over the wall, and the
    certified re-check must refuse that path. The restarts then certify every motion."""
    fn = wall(0.002)
    lo, hi, start, goal = [-1, -1], [1, 1], np.array([-0.5, 0.2]), np.array([0.5, 0.2])
    sampled = PlanConfig(motion_spacing_m=0.05)
    res = plan_function(fn, lo, hi, start, goal, 1.0, time=1.0, seed=0, config=sampled)
    assert not res.found and res.path is None
    assert res.reason.startswith("the dense re-check rejected"), res.reason
    prob = Problem.from_function(fn, lo, hi, start, goal, lipschitz=1.0, name="thin")
    res, attempts = plan_attempts(prob, time=2.0, seed=0, config=sampled)
    assert not res.found and attempts == 2
    assert "no solution" in res.reason or "approximate" in res.reason, res.reason


@requires_ompl
def test_attempts_take_new_seeds_and_numbers_go_on(monkeypatch):
    monkeypatch.setattr(witness, "FIRST_ATTEMPT", 0.1)
    prob = load_scenario("planar-2dof").problem()
    res, nxt = plan_attempts(prob, time=0.35, seed=5)
    # 0.1 s, then the 0.25 s left (shorter than 1.5 x the next attempt's 0.2 s)
    assert nxt == 2 and not res.found
    assert res.seed == 5 + witness.SEED_STRIDE
    res, nxt = plan_attempts(prob, time=0.1, seed=5, attempt=nxt)
    assert nxt == 3 and res.seed == 5 + 2 * witness.SEED_STRIDE


@requires_ompl
def test_attempts_replay_for_the_same_seed():
    sc = load_scenario(OPEN)
    prob = sc.problem()
    runs = [plan_attempts(prob, time=5.0, seed=3) for _ in range(2)]
    assert runs[0][0].found and runs[0][1] == runs[1][1]
    np.testing.assert_array_equal(runs[0][0].path, runs[1][0].path)
    _assert_valid_witness(runs[0][0], sc.sdf, sc.start, sc.goal)


@pytest.mark.parametrize("spacing", [0.0, -1.0, float("nan"), "5 mm"])
def test_bad_motion_spacing_is_an_input_error(spacing):
    with pytest.raises(InputError, match="motion_spacing_m"):
        PlanConfig(motion_spacing_m=spacing)


def test_bad_attempt_number_is_an_input_error():
    prob = load_scenario("planar-2dof").problem()
    with pytest.raises(InputError, match="attempt"):
        plan_attempts(prob, time=0.1, attempt=-1)


@requires_ompl
def test_plan_command_reports_a_checked_path_and_its_attempts(capsys):
    from nopath.cli.main import main

    assert main(["plan", str(OPEN), "--time", "5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["found"] is True and out["attempts"] >= 1
    sc = load_scenario(OPEN)
    assert _dense_free(sc.sdf, out["path"]) > 0, "independent fine sampling found a collision"
    assert main(["plan", "planar-2dof", "--time", "1.2"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("NO PATH FOUND by rrtconnect within 1.2 s (1 attempt; last:")
    assert "not a proof of infeasibility" in text
