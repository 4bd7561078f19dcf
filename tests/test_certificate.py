"""End-to-end certificates on analytic obstacle regions whose answer is known by construction.

Each region is built from closed-form pieces (shells, slabs, balls) whose connectivity we know
without running any of our code: a closed shell separates its inside from its outside, a slab
across the whole box separates its two sides, a hole or a window much wider than the resolution
reconnects them. The expected verdicts are therefore independent of the tracer.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import nopath
from nopath.certificate import CertifyConfig, certify_function
from nopath.notes import codes

# Resolution per dimension: every feature below is at least 0.3 thick, which is wider than the
# longest lattice edge (lambda * sqrt(2m(d+1-m)/(d+1)): 0.058, 0.113, 0.155, 0.208), so the
# expected answers hold at these resolutions; coarse enough to keep the suite fast.
RES = {2: 0.05, 3: 0.08, 4: 0.1, 5: 0.12}
H = 0.15  # half thickness of shells and walls
DIMS = sorted(RES)


def _union(*parts):
    """fn = min over parts with the argmin as obstacle id (parts are callables X -> (N,))."""

    def fn(X):
        vals = np.stack([p(X) for p in parts])
        return vals.min(axis=0), vals.argmin(axis=0)

    return fn


def shell(center, radius, half_thickness):
    c = np.asarray(center, dtype=float)
    return lambda X: np.abs(np.linalg.norm(X - c, axis=1) - radius) - half_thickness


def ball(center, radius):
    c = np.asarray(center, dtype=float)
    return lambda X: np.linalg.norm(X - c, axis=1) - radius


def slab(axis, half_thickness):
    return lambda X: np.abs(X[:, axis]) - half_thickness


def minus(a, b):
    """Region a with region b carved out: max(f_a, -f_b)."""
    return lambda X: np.maximum(a(X), -b(X))


def box(d, half=1.0):
    return -half * np.ones(d), half * np.ones(d)


def point(d, x0):
    q = np.zeros(d)
    q[0] = x0
    return q


def _certify(fn, d, start, goal, names, half=1.0, **kw):
    lo, hi = box(d, half)
    return certify_function(
        fn,
        lo,
        hi,
        start,
        goal,
        resolution=RES[d],
        rays=kw.pop("rays", 4),
        seed=kw.pop("seed", 1),
        obstacle_names=names,
        **kw,
    )


@pytest.mark.parametrize("d", DIMS)
def test_closed_shell_around_start_is_infeasible(d):
    fn = _union(shell(point(d, -0.3), 0.5, H))
    cert = _certify(fn, d, point(d, -0.3), point(d, 0.7), ["shell"])
    assert cert.verdict == "infeasible", cert.to_dict()
    assert cert.culprits == ["shell"]
    sep = [c for c in cert.components if c.separating]
    assert sep and all(c.crossings % 2 == 1 for c in sep)


@pytest.mark.parametrize("d", DIMS)
def test_shell_with_wide_hole_is_not_infeasible(d):
    c = point(d, -0.3)
    hole_center = c.copy()
    hole_center[1] += 0.5  # on the shell, off the segment
    fn = _union(minus(shell(c, 0.5, H), ball(hole_center, 0.35)))
    cert = _certify(fn, d, c, point(d, 0.7), ["shell"])
    assert cert.verdict == "not_separated", cert.to_dict()
    assert cert.culprits == []


@pytest.mark.parametrize("d", DIMS)
def test_wall_across_the_box_is_infeasible(d):
    fn = _union(slab(0, H))
    cert = _certify(fn, d, point(d, -0.5), point(d, 0.5), ["wall"])
    assert cert.verdict == "infeasible", cert.to_dict()
    # the wall |x0| <= H spans the whole box in every other coordinate: the separating surface
    # is closed by both limits of q1 .. q{d-1}, and by no limit of q0 (exact truth)
    faces = [f"limit:q{i}:{side}" for i in range(1, d) for side in ("lower", "upper")]
    assert cert.culprits == ["wall", *faces]
    assert any(c.reaches_boundary for c in cert.components if c.separating)


@pytest.mark.parametrize("d", DIMS)
def test_wall_with_wide_window_is_not_infeasible(d):
    window = np.zeros(d)
    window[1] = 0.5
    fn = _union(minus(slab(0, H), ball(window, 0.4)))
    cert = _certify(fn, d, point(d, -0.5), point(d, 0.5), ["wall"])
    assert cert.verdict == "not_separated", cert.to_dict()


@pytest.mark.parametrize("d", DIMS)
def test_blob_entered_and_left_is_not_infeasible(d):
    fn = _union(ball(np.zeros(d), 0.3))
    cert = _certify(fn, d, point(d, -0.7), point(d, 0.7), ["blob"])  # blob radius 0.3
    assert cert.verdict == "not_separated", cert.to_dict()
    crossed = [c for c in cert.components if c.crossings]
    assert crossed and all(c.crossings == 2 for c in crossed)


@pytest.mark.parametrize("d", DIMS)
def test_nested_shells_blame_only_the_separating_one(d):
    c = point(d, 0.0)
    outer = shell(c, 0.95, H)  # encloses the start: odd parity
    inner = shell(point(d, 0.25), 0.15, 0.06)  # the segment passes through it: even parity
    fn = _union(outer, inner)
    cert = _certify(fn, d, c, point(d, 1.3), ["outer", "inner"], half=1.5)
    assert cert.verdict == "infeasible", cert.to_dict()
    assert cert.culprits == ["outer"]
    inner_comps = [x for x in cert.components if "inner" in x.obstacles]
    assert inner_comps and all(not x.separating for x in inner_comps)


def test_segment_without_crossing_is_not_separated_at_once():
    fn = _union(ball([0.0, 0.8], 0.1))
    cert = certify_function(fn, [-1, -1], [1, 1], [-0.5, 0], [0.5, 0], resolution=0.1)
    assert cert.verdict == "not_separated"
    assert cert.edges == 0 and cert.segment_crossings == 0


@pytest.mark.parametrize("d", [2, 3])
def test_parity_modes_agree(d):
    fn = _union(shell(point(d, -0.3), 0.5, H), ball(point(d, 0.5), 0.15))
    a = _certify(fn, d, point(d, -0.3), point(d, 0.8), ["shell", "ball"])
    b = _certify(
        fn,
        d,
        point(d, -0.3),
        point(d, 0.8),
        ["shell", "ball"],
        config=CertifyConfig(parity="sampled"),
    )
    assert a.verdict == b.verdict == "infeasible"
    assert a.culprits == b.culprits
    assert [c.crossings for c in a.components] == [c.crossings for c in b.components]


def test_default_obstacle_names_and_plain_values():
    f = shell([-0.3, 0.0], 0.45, 0.1)
    cert = certify_function(f, [-1, -1], [1, 1], [-0.3, 0], [0.7, 0], resolution=0.05, rays=0)
    assert cert.verdict == "infeasible"
    # fn returned values only: the whole region is one obstacle
    assert cert.culprits == ["obstacle 0"]
    fn = _union(f)
    cert = certify_function(fn, [-1, -1], [1, 1], [-0.3, 0], [0.7, 0], resolution=0.05)
    assert cert.culprits == ["obstacle 0"]


def test_json_round_trip_and_determinism():
    fn = _union(shell([-0.3, 0.0, 0.0], 0.45, 0.1))
    args = (fn, [-1] * 3, [1] * 3, [-0.3, 0, 0], [0.7, 0, 0])
    a = certify_function(*args, resolution=0.08, rays=8, seed=3).to_dict()
    b = certify_function(*args, resolution=0.08, rays=8, seed=3).to_dict()
    for x in (a, b):
        x.pop("timings")
    assert a == b
    assert json.loads(json.dumps(a)) == a
    for key in (
        "verdict",
        "culprits",
        "components",
        "resolution",
        "circumradius",
        "lambda_max",
        "edges",
        "fn_evals",
        "incomplete",
    ):
        assert key in a
    assert a["lambda_max"] is None
    assert set(a["components"][0]) >= {"crossings", "separating", "obstacles", "edges"}


def test_edge_budget_gives_unknown():
    fn = _union(shell([-0.3, 0.0, 0.0], 0.45, 0.1))
    cert = certify_function(
        fn,
        [-1] * 3,
        [1] * 3,
        [-0.3, 0, 0],
        [0.7, 0, 0],
        resolution=0.05,
        config=CertifyConfig(max_edges=100),
    )
    assert cert.verdict == "unknown"
    assert cert.incomplete == "max_edges"
    assert cert.culprits == []


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(start=[0.15, 0.0]), "start is in collision"),
        (dict(goal=[-0.3, 0.45]), "goal is in collision"),
        (dict(start=[-2.0, 0.0]), "outside the joint limits"),
        (dict(goal=[0.7, 0.0, 0.0]), "must have 2 entries"),
        (dict(start=[np.nan, 0.0]), "finite"),
        (dict(lower=[1.0, -1.0]), "lower must be < upper"),
        (dict(resolution=0.0), "resolution"),
        (dict(resolution=-1.0), "resolution"),
        (dict(rays=-1), "rays"),
        (dict(lower=[-1.0], upper=[1.0], start=[0.0], goal=[0.5]), "2 to 7 dimensions"),
        (dict(lower=[-1.0] * 8, upper=[1.0] * 8, start=[0.0] * 8, goal=[0.5] * 8), "2 to 7"),
    ],
)
def test_input_errors(kwargs, message):
    fn = _union(shell([-0.3, 0.0], 0.45, 0.1))
    args = dict(lower=[-1.0, -1.0], upper=[1.0, 1.0], start=[-0.3, 0.0], goal=[0.7, 0.0])
    args.update(kwargs)
    opts = {k: args.pop(k) for k in ("resolution", "rays") if k in args}
    with pytest.raises(nopath.InputError, match=message):
        certify_function(fn, args["lower"], args["upper"], args["start"], args["goal"], **opts)
    assert issubclass(nopath.InputError, ValueError)


def test_endpoint_hugging_the_obstacle_still_certified():
    # The start is 0.003 inside the shell's hollow, far closer than a lattice cell (circumradius
    # 0.067): the concave distance there makes the interpolant negative at the start for some
    # lattice offsets. The parity is then taken at a free vertex joined to the start by a
    # segment verified with the Lipschitz bound (the shell's distance is 1-Lipschitz).
    fn = _union(shell([-0.3, 0.0], 0.5, H))
    start = [-0.3 + 0.5 - H - 0.003, 0.0]
    anchored = 0
    sampled = 0
    for seed in range(8):
        kw = dict(
            resolution=0.1,
            rays=4,
            seed=seed,
            obstacle_names=["shell"],
            config=CertifyConfig(witness_time=0),
        )
        cert = certify_function(fn, [-1, -1], [1, 1], start, [0.6, 0.0], lipschitz=1.0, **kw)
        assert cert.verdict == "infeasible", cert.to_dict()
        assert cert.culprits == ["shell"]
        hit = "endpoint_anchor" in codes(cert.notes)
        anchored += hit
        # Without a Lipschitz bound the anchor segment is only sampled: it never decides.
        plain = certify_function(fn, [-1, -1], [1, 1], start, [0.6, 0.0], **kw)
        if hit:
            assert plain.verdict == "unknown", plain.to_dict()
            assert plain.incomplete == "endpoint_within_one_cell"
            assert "anchor_sampled_only" in codes(plain.notes)
            sampled += 1
        else:
            assert plain.verdict == "infeasible"
    assert anchored >= 1 and sampled == anchored, "no seed exercised the near-endpoint rule"


@pytest.mark.parametrize("d", [2, 3])
def test_wall_ending_at_the_joint_limits_is_infeasible(d):
    # The wall stops exactly at the box faces: inside the joint limits there is no way around,
    # although a box grown by one lattice cell would offer one.
    def wall(X):
        return np.maximum(np.abs(X[:, 0]) - H, np.max(np.abs(X[:, 1:]), axis=1) - 1.0)

    cert = _certify(_union(wall), d, point(d, -0.5), point(d, 0.5), ["wall"])
    assert cert.verdict == "infeasible", cert.to_dict()


def test_limits_of_an_inert_coordinate_are_not_culprits():
    # A wall |x0| <= H across the box [-1, 1]^3: the separating surface is two planes x0 = +-H,
    # each reaching the faces of q1 and q2. Nothing depends on q1 or q2, but the problem only
    # says so for q2: q2's faces are then no culprit (widening them cannot open a path), q1's
    # still are, and the verdict stays.
    from nopath.certificate import certify_problem

    def wall(X):
        return np.abs(X[:, 0]) - H

    lo, hi = box(3, 1.0)
    kw = dict(names=["wall"], resolution=RES[3], lipschitz=1.0)
    plain = nopath.Problem.from_function(wall, lo, hi, point(3, -0.5), point(3, 0.5), **kw)
    inert = nopath.Problem.from_function(
        wall, lo, hi, point(3, -0.5), point(3, 0.5), inert=(2,), **kw
    )
    cfg = CertifyConfig(witness_time=0)
    a, b = certify_problem(plain, config=cfg), certify_problem(inert, config=cfg)
    assert a.verdict == b.verdict == "infeasible"
    faces = [f"limit:q{i}:{s}" for i in (1, 2) for s in ("lower", "upper")]
    assert a.culprits == ["wall", *faces]
    assert b.culprits == ["wall", *faces[:2]]
    assert "inert_joint_limits" in codes(b.notes) and "inert_joint_limits" not in codes(a.notes)
    with pytest.raises(nopath.InputError, match="inert"):
        nopath.Problem.from_function(wall, lo, hi, point(3, -0.5), point(3, 0.5), inert=(3,))


@pytest.mark.parametrize("d", [2, 3, 4])
def test_early_stop_gives_the_full_trace_answer(d):
    c = point(d, -0.3)
    hole_center = c.copy()
    hole_center[1] += 0.5
    fn = _union(minus(shell(c, 0.5, H), ball(hole_center, 0.35)), ball(point(d, 0.55), 0.15))
    full = _certify(
        fn, d, c, point(d, 0.85), ["shell", "ball"], config=CertifyConfig(early_stop=False)
    )
    fast = _certify(fn, d, c, point(d, 0.85), ["shell", "ball"])
    assert full.verdict == fast.verdict == "not_separated"
    assert full.trace.stopped is None
    assert fast.trace.stopped == "parity_settled"
    assert fast.edges < full.edges


# ---------------------------------------------------------------- unknown reasons, peak memory
_SHELL_ARGS = ([-1] * 3, [1] * 3, [-0.3, 0, 0], [0.7, 0, 0])


def test_every_unknown_reason_has_a_meaning():
    from nopath.certificate import reasons

    constants = {v for k, v in vars(reasons).items() if k.isupper() and isinstance(v, str)}
    assert constants == set(reasons.UNKNOWN_REASONS), "every constant is a registered reason"
    for code, text in reasons.UNKNOWN_REASONS.items():
        assert text and "\n" not in text and len(text) < 200, f"{code}: one line, please"
    with pytest.raises(ValueError, match=r"not in nopath\.certificate\.reasons"):
        reasons.check_reason("out_of_luck")


@pytest.mark.parametrize(
    ("config", "reason"),
    [
        (CertifyConfig(max_edges=100), "max_edges"),
        (CertifyConfig(max_seconds=1e-9), "max_seconds"),
        (CertifyConfig(max_memory_bytes=1), "max_memory"),
    ],
)
def test_budget_reasons_are_registered(config, reason):
    from nopath.certificate.reasons import UNKNOWN_REASONS

    fn = _union(shell([-0.3, 0.0, 0.0], 0.45, 0.1))
    cfg = dataclasses.replace(config, witness_time=0.0)
    cert = certify_function(fn, *_SHELL_ARGS, resolution=0.05, rays=0, config=cfg)
    assert (cert.verdict, cert.incomplete) == ("unknown", reason)
    assert cert.incomplete in UNKNOWN_REASONS


def test_every_reason_the_pipeline_gives_is_registered():
    """Each ``Verdict(...)`` of the pipeline names a registry constant, or passes the trace's
    own stop reason on (the budgets, checked above by running them)."""
    import ast
    import inspect

    from nopath.certificate import pipeline, reasons

    tree = ast.parse(inspect.getsource(pipeline))
    calls = [
        n
        for n in ast.walk(tree)
        if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "Verdict"
    ]
    why = [c.args[1] for c in calls if len(c.args) > 1]
    assert len(why) >= 5, "the walk found the pipeline's unknown verdicts"
    for arg in why:
        if isinstance(arg, ast.Attribute):
            assert ast.unparse(arg) == "trace.incomplete", ast.unparse(arg)
        else:
            assert isinstance(arg, ast.Name), f"a reason must be a registry constant: {arg}"
            assert getattr(reasons, arg.id) in reasons.UNKNOWN_REASONS, arg.id
    with pytest.raises(ValueError, match=r"not in nopath\.certificate\.reasons"):
        pipeline.Verdict("unknown", "a_typo")


def test_report_says_what_an_unknown_reason_means():
    from nopath.certificate.reasons import UNKNOWN_REASONS
    from nopath.cli.report import format_certificate

    fn = _union(shell([-0.3, 0.0, 0.0], 0.45, 0.1))
    cfg = CertifyConfig(max_edges=100, witness_time=0.0)
    cert = certify_function(fn, *_SHELL_ARGS, resolution=0.05, rays=0, config=cfg)
    assert f"Reason: max_edges: {UNKNOWN_REASONS['max_edges']}" in format_certificate(cert)


def test_peak_memory_per_stage_in_timings_and_json():
    import os

    from nopath.certificate.memory import METHODS
    from nopath.cli.report import format_certificate

    machine = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    fn = _union(shell([-0.3, 0.0, 0.0], 0.45, 0.1))
    cert = certify_function(fn, *_SHELL_ARGS, resolution=0.08, rays=4, seed=3)
    pr = cert.peak_rss
    assert pr is not None and pr.method in METHODS
    if pr.method != "unavailable":
        assert {"seeding", "trace", "witness", "total", "process"} <= set(pr.bytes)
        for stage, n in pr.bytes.items():
            assert 0 < n <= machine, f"{stage}: {n} bytes (machine: {machine})"
        assert max(pr.bytes[k] for k in ("seeding", "trace", "witness")) <= pr.bytes["total"]
        assert pr.bytes["total"] <= pr.bytes["process"]
        assert "  peak memory     seeding " in format_certificate(cert)
    d = json.loads(json.dumps(cert.to_dict()))
    assert d["timings"]["peak_rss"] == pr.to_dict()
    assert set(d["timings"]["peak_rss"]) == {"method", "bytes"}


def test_peak_memory_resets_between_stages():
    from nopath.certificate import memory

    meter = memory.StageMemory()
    if meter.method != memory.PER_STAGE:
        pytest.skip(f"the high-water mark cannot be reset here ({meter.method})")
    meter.begin()
    big = np.ones(50_000_000)  # 400 MB, touched
    meter.end("big")
    del big
    meter.begin()
    small = np.ones(10)
    meter.end("small")
    del small
    got = meter.result().bytes
    assert got["big"] - got["small"] > 300e6, got
    assert got["total"] >= got["big"] and got["process"] >= got["total"]


def test_peak_memory_without_reset_is_cumulative():
    from nopath.certificate import memory

    meter = memory.StageMemory(method=memory.CUMULATIVE)
    seen = []
    for stage in ("a", "b", "c"):
        meter.begin()
        meter.end(stage)
        seen.append(meter.result().bytes[stage])
    assert seen == sorted(seen) and seen[0] > 0, "ru_maxrss never goes down"


def test_removed_aliases_of_0_1_0():
    fn = _union(shell([-0.3, 0.0, 0.0], 0.45, 0.1))
    with pytest.raises(TypeError, match="sigma_max"):
        certify_function(fn, *_SHELL_ARGS, resolution=0.08, sigma_max=1.0)
    cert = certify_function(fn, *_SHELL_ARGS, resolution=0.08, rays=0)
    assert not hasattr(cert, "seeds")
    d = cert.to_dict()
    assert "seeds" not in d and "seed" not in d["timings"]
    assert d["trace_seeds"] == cert.trace_seeds and "seeding" in d["timings"]


@pytest.mark.parametrize("name", ["planar-2dof", "shoulder-joint", "4dof-link3"])
def test_a_whole_separating_component_ends_the_trace_with_the_full_traces_answer(name):
    """The early stop at a whole odd component: the verdict of the trace run to its end, the
    component itself equal to one of that trace's separating components, culprits a subset of
    its culprits, and the components left open marked partial (never separating)."""
    early = nopath.certify(name, config=CertifyConfig(witness_time=0))
    full = nopath.certify(name, config=CertifyConfig(witness_time=0, early_stop=False))
    assert early.verdict == full.verdict == "infeasible"
    assert "separation_settled" in [n.code for n in early.notes]
    assert "separation_settled" not in [n.code for n in full.notes]
    assert all(c.complete for c in full.components)
    sep = [c for c in early.components if c.separating]
    assert sep and all(c.complete and c.crossings % 2 for c in sep)
    whole = {
        (c.edges, c.crossings, frozenset(c.obstacles)) for c in full.components if c.separating
    }
    for c in sep:
        assert (c.edges, c.crossings, frozenset(c.obstacles)) in whole
    assert not any(c.separating for c in early.components if not c.complete)
    assert set(early.culprits) <= set(full.culprits)


@pytest.mark.skipif(
    __import__("importlib").util.find_spec("ompl") is None, reason="needs OMPL (nopath[plan])"
)
def test_a_path_after_a_cut_trace_is_feasible_with_no_reason_left():
    # A disc the segment enters and leaves: the trace is cut at 5 edges, then the witness finds
    # a path round the disc. The answer is feasible; `incomplete` (why an answer is unknown)
    # is empty, and a note says the trace stopped early.
    fn = _union(ball(np.zeros(2), 0.3))
    cert = _certify(
        fn,
        2,
        point(2, -0.7),
        point(2, 0.7),
        ["disc"],
        lipschitz=1.0,
        config=CertifyConfig(max_edges=5, witness_first=0.0, witness_unresolved=5.0),
    )
    assert cert.verdict == "feasible", cert.to_dict()
    assert cert.traced_verdict == "unknown"
    assert cert.incomplete is None
    assert "trace_incomplete" in codes(cert.notes)


@pytest.mark.parametrize("bad", ["abc", [1.0, 2.0], [[np.nan, 0.0]]])
def test_witness_hints_are_validated(bad):
    from nopath.errors import InputError

    with pytest.raises(InputError, match="witness_hints"):
        CertifyConfig(witness_hints=bad)


def test_witness_hints_of_another_width_fail_before_tracing():
    from nopath.errors import InputError

    with pytest.raises(InputError, match="witness_hints have 3 coordinates, the problem has 2"):
        nopath.certify("planar-2dof", config=CertifyConfig(witness_hints=np.zeros((4, 3))))


@pytest.mark.skipif(
    __import__("importlib").util.find_spec("ompl") is None, reason="needs OMPL (nopath[plan])"
)
def test_the_guided_search_samples_around_the_witness_hints(monkeypatch):
    # The cut trace of the disc above leaves the answer open, so the guided search runs; the
    # hints given in the configuration reach it after the traced ones.
    import nopath.certificate.witness_search as ws

    seen = {}
    real = ws.guided_plan

    def spy(prob, hints, seconds, seed):
        seen["hints"] = np.asarray(hints)
        return real(prob, hints, seconds, seed)

    monkeypatch.setattr(ws, "guided_plan", spy)
    extra = np.array([[0.0, 0.5], [0.1, 0.5]])
    cert = _certify(
        _union(ball(np.zeros(2), 0.3)),
        2,
        point(2, -0.7),
        point(2, 0.7),
        ["disc"],
        lipschitz=1.0,
        config=CertifyConfig(
            max_edges=5, witness_first=0.0, witness_unresolved=5.0, witness_hints=extra
        ),
    )
    assert cert.verdict == "feasible", cert.to_dict()
    assert seen["hints"].shape[0] > 2
    assert np.array_equal(seen["hints"][-2:], extra)
