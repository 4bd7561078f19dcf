"""The front doors of certification: :func:`certify` (problems and scenarios) and
:func:`certify_function` (any function of the configuration on a box)."""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from nopath._compile import CompileClock
from nopath.certificate.config import CertifyConfig
from nopath.certificate.pipeline import certify_problem
from nopath.certificate.refine import certify_auto
from nopath.certificate.result import Certificate
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.scenarios import Scenario, as_problem


def certify(
    problem: Problem | Scenario | str | Path,
    resolution: float | str | None = None,
    rays: int | None = None,
    seed: int = 0,
    config: CertifyConfig | None = None,
) -> Certificate:
    """Certify a problem: is its goal separated from its start, and by which obstacles?

    ``problem`` is a :class:`~nopath.cspace.Problem`, a :class:`~nopath.scenarios.Scenario`, a
    built-in scenario name or a scenario file. ``resolution`` and ``rays`` default to the
    problem's own; ``seed`` draws the lattice offset and the ray directions. See
    :mod:`nopath.certificate.result` for the verdicts. Raises :class:`nopath.InputError` for
    invalid input, including a start or goal in collision (naming the colliding pairs).

    ``resolution="auto"`` refines from a coarse resolution until a path, a proof or the budget
    (:func:`nopath.certificate.refine.certify_auto`).
    """
    if isinstance(resolution, str) and resolution != "auto":
        raise InputError(f"resolution must be a number or 'auto', got {resolution!r}")
    with CompileClock() as clock:
        t0 = time.perf_counter()
        prob = as_problem(problem)
        t_model = time.perf_counter() - t0
        if resolution == "auto":
            cert = certify_auto(prob, rays, seed, config)
        else:
            cert = certify_problem(prob, resolution, rays, seed, config)
    return _with_setup_timings(cert, t_model, clock.seconds)


def _with_setup_timings(cert: Certificate, model: float, compile_s: float) -> Certificate:
    """``cert`` with ``timings["model"]`` (building the collision model from a scenario: 0 for
    a Problem), ``timings["compile"]`` (Numba compiling kernels on first use, inside the other
    stages' times) and a ``total`` that counts the model."""
    t = dict(cert.timings)
    t["model"] = model
    t["compile"] = compile_s
    t["total"] = t.get("total", 0.0) + model
    return dataclasses.replace(cert, timings=t)


def certify_function(
    fn: Callable[[np.ndarray], object],
    lower,
    upper,
    start,
    goal,
    resolution: float = 0.1,
    rays: int = 100,
    seed: int = 0,
    obstacle_names: Sequence[str] | None = None,
    config: CertifyConfig | None = None,
    *,
    lambda_max: float | None = None,
    lipschitz: float | None = None,
    periodic=None,
    clearance_bound: Callable[[np.ndarray], object] | None = None,
) -> Certificate:
    """Certify whether ``goal`` is separated from ``start`` by the zero set of ``fn``.

    Args:
        fn: ``fn(Q)`` with ``Q`` a float64 array (N, d) returns values (N,) or ``(values (N,),
            obstacle_ids (N,) int)``. ``fn <= 0`` is the obstacle region (sign rule).
            ``fn`` must be deterministic (the same Q gives the same values, in any batch).
        lower, upper: (d,) joint-limit box, 2 <= d <= 7.
        start, goal: (d,) configurations inside the box with ``fn > 0``.
        resolution: lattice resolution λ (> 0).
        rays: rays cast per inside midpoint (Alg. 1); 0 disables ray seeds.
        seed: random seed of the lattice offset and the ray directions.
        obstacle_names: name per obstacle id; default ``"obstacle <id>"``.
        config: further options (:class:`CertifyConfig`).
        lambda_max: heuristic largest safe resolution, reported (and warned about) when given.
        lipschitz: a Lipschitz bound ``L`` of the clearance bound (Euclidean norm in ``q``), so
            that ``c(q) > 0`` certifies the ball of radius ``c(q) / L`` free. It enables the
            witness-path search and makes the free-anchor segments verified; without it they
            are only sampled, and a sampled anchor never decides a verdict.
        periodic: (d,) bool, coordinates that wrap with period ``upper - lower`` (continuous
            joints); ``fn`` must be periodic in them. Default: none.
        clearance_bound: the function that certifies paths: like ``fn`` but every positive
            value is a guaranteed lower bound of the clearance. Default ``fn`` itself, which
            must then be one.
    """
    prob = Problem.from_function(
        fn,
        lower,
        upper,
        start,
        goal,
        periodic=periodic,
        names=obstacle_names,
        lipschitz=lipschitz,
        clearance_bound=clearance_bound,
        lambda_max=lambda_max,
        resolution=resolution,
        rays=rays,
        name="fn",
    )
    return certify_problem(prob, resolution, rays, seed, config)
