"""``--resolution auto``: certify from a coarse resolution down, until a path, a proof or the
budget.

Each level certifies the whole problem at ``λ`` (with the proof search after an ``infeasible``
trace) and stops at an answer that does not depend on the resolution: ``feasible`` (a verified
path) or a proven ``infeasible``. Otherwise ``λ`` is halved: a finer lattice can open a passage
the coarse one closed (the witness then finds it) or give the proof a surface that closes. The
refinement is global (every level re-traces the whole boundary), not local to the places that
could hide a passage.
"""

from __future__ import annotations

import dataclasses
import time

from nopath.certificate.config import CertifyConfig
from nopath.certificate.pipeline import certify_problem
from nopath.certificate.result import Certificate
from nopath.cspace.problem import Problem
from nopath.errors import InputError
from nopath.notes import Note

#: The coarsest level is this many times the problem's default resolution.
START_FACTOR = 2.0


def certify_auto(
    problem: Problem,
    rays: int | None = None,
    seed: int = 0,
    config: CertifyConfig | None = None,
    *,
    start: float | None = None,
    levels: int = 4,
    time_budget: float = 180.0,
) -> Certificate:
    """Certify ``problem`` at ``start, start/2, ...`` (``levels`` resolutions at most, default
    start: twice the problem's resolution) within ``time_budget`` seconds.

    Returns the certificate of the last level run, with :attr:`Certificate.refinement` listing
    every level ``{resolution, verdict, proven, edges, seconds}`` in order.
    """
    cfg = config or CertifyConfig()
    if isinstance(levels, bool) or not isinstance(levels, int) or levels < 1:
        raise InputError(f"levels must be an integer >= 1, got {levels!r}")
    if not time_budget > 0:
        raise InputError(f"time_budget must be > 0 seconds, got {time_budget!r}")
    lam = float(start) if start is not None else START_FACTOR * problem.resolution
    if not lam > 0:
        raise InputError(f"start resolution must be > 0, got {start!r}")
    t0 = time.perf_counter()
    steps: list[dict] = []
    cert: Certificate | None = None
    for k in range(levels):
        left = time_budget - (time.perf_counter() - t0)
        if left <= 0:
            break
        # a coarse level's proof gets a share of what is left; the finest gets all of it
        share = left if k == levels - 1 else left / 3.0
        level_cfg = dataclasses.replace(
            cfg,
            prove=True,
            proof_time=max(1.0, min(cfg.proof_time, share)),
            max_seconds=min(cfg.max_seconds, left),
        )
        t1 = time.perf_counter()
        cert = certify_problem(problem, lam, rays, seed, level_cfg)
        proven = bool(cert.proof is not None and cert.proof.proven)
        steps.append(
            {
                "resolution": lam,
                "verdict": cert.verdict,
                "proven": proven,
                "edges": int(cert.edges),
                "seconds": time.perf_counter() - t1,
            }
        )
        if cert.verdict == "feasible" or proven:
            break
        lam /= 2.0
    assert cert is not None
    seq = ", ".join(
        f"λ={s['resolution']:g}: {s['verdict']}{' (proven)' if s['proven'] else ''}" for s in steps
    )
    notes = [*cert.notes, Note("refined", f"resolutions tried, coarse to fine: {seq}")]
    return dataclasses.replace(cert, refinement=steps, notes=notes)
