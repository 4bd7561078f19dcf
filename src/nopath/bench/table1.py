"""The Table I benchmark: our certificate beside the paper's timings and three baselines.

For each scenario ``bench_scenario`` measures, in one process and one run:

* the certificate itself, ``trials`` times with seeds ``0 .. trials-1`` and no witness search
  (``witness_time=0``, so the verdict is the tracer's own): seed, tracing and total time as
  mean ± std, edges traced, ``fn`` evaluations, verdict and culprits. The first ``certify``
  call on a scenario is timed separately as *cold* (in the first scenario of a process it
  includes numba's compilation or cache loading) and excluded from the statistics;
* the witness planner (OMPL, ``evidence.witness``) on its own budget: path found or not, time
  and the
  minimum clearance along the re-checked path;
* the dense lattice flood fill (``evidence.grid``) at the same λ and seed 0: connected or not,
  time, vertices;
* the SVM-manifold proof (``evidence.svm``, the paper's baseline [Li & Dantam]) on its own budget.

``run_bench`` collects these into a JSON-ready payload stamped with the CPU model, thread count and
package versions; ``format_markdown`` renders it as a table beside the paper's Table I (RTX 4060
GPU + 16-core CPU). Disagreements are flagged, never hidden: a traced ``infeasible`` with a
witness path is a resolution artefact, and a dense lattice that disagrees with the tracer is
reported as such. Timings are measurements, never test assertions.
"""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import platform
import re
import sys
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from nopath.errors import InputError

# --- the paper's Table I -------------------------------------------------------------------


@dataclass(frozen=True)
class PaperRow:
    """One row of the paper's Table I (seconds; RTX 4060 GPU + 16-core CPU)."""

    label: str
    """Row label as printed in the paper."""
    tracing: float
    """Tracing time, mean."""
    tracing_std: float
    """Tracing time, standard deviation."""
    seed: float
    """Seed-generation time."""
    total: float
    """Total time, mean."""
    total_std: float
    """Total time, standard deviation."""
    svm: float
    """SVM baseline time (the paper's implementation of Li & Dantam), mean."""
    svm_std: float
    """SVM baseline time, standard deviation."""


PAPER_TABLE1: dict[str, PaperRow] = {
    "4dof-link2": PaperRow("4DOF(link 2)", 5.12, 0.03, 0.50, 5.62, 0.02, 52.63, 4.90),
    "4dof-link3": PaperRow("4DOF(link 3)", 3.05, 0.01, 0.23, 3.28, 0.01, 31.15, 8.19),
    "shoulder-joint": PaperRow("Shoulder-Joint", 2.33, 0.03, 0.23, 2.56, 0.02, 39.20, 4.59),
    "scara-small": PaperRow("SCARA(small)", 6.44, 0.02, 0.34, 6.79, 0.02, 74.40, 7.24),
    "scara-big": PaperRow("SCARA(big)", 4.99, 0.03, 0.35, 5.35, 0.03, 80.00, 9.51),
    "universal": PaperRow("Universal", 81.49, 0.29, 0.20, 81.69, 0.29, 253.33, 54.10),
    "packbot-near": PaperRow("Packbot (near)", 261.04, 0.86, 0.16, 261.20, 0.86, 494.82, 173.16),
    "packbot-far": PaperRow("Packbot (far)", 253.71, 0.79, 0.08, 253.79, 0.80, 433.22, 154.13),
}
"""Table I of the paper keyed by our built-in scenario name (``-alt`` variants share a row)."""

PAPER_HARDWARE = "RTX 4060 GPU + 16-core CPU"

_ALT = re.compile(r"-alt\d*$")

ARTEFACT_FLAG = "path exists: certificate resolution artefact"
GRID_FLAG = "dense lattice disagrees with the tracer"


def paper_row(name: str) -> PaperRow | None:
    """The paper's Table I row of a scenario name (``packbot-near-alt2`` -> Packbot (near))."""
    return PAPER_TABLE1.get(_ALT.sub("", name))


def default_scenarios() -> list[str]:
    """The paper's eight scenarios that are built in, each followed by its ``-alt`` variants."""
    from nopath.scenarios import builtin_names

    names = builtin_names()
    out: list[str] = []
    for base in PAPER_TABLE1:
        if base in names:
            out.append(base)
        out.extend(sorted(n for n in names if n != base and _ALT.sub("", n) == base))
    return out


# --- configuration and results -------------------------------------------------------------


@dataclass(frozen=True)
class BenchConfig:
    """Options of :func:`run_bench` (the ``nopath bench`` flags)."""

    trials: int = 5
    """Warm certify trials per scenario (seeds 0 .. trials-1)."""
    resolution: float | None = None
    """Lattice resolution λ for all runs; None: each scenario's own."""
    rays: int | None = None
    """Rays per inside midpoint; None: each scenario's own."""
    witness_time: float = 10.0
    """Seconds of the separate witness-planner run (seed 0)."""
    svm_time: float = 60.0
    """Seconds of the SVM-proof baseline (seed 0)."""
    max_seconds: float = 900.0
    """Tracing budget of each certify call; past it the verdict is ``unknown``."""
    max_edges: int = 50_000_000
    """Edge budget of each certify call (certify's default); past it the verdict is ``unknown``."""
    grid: bool = True
    """Run the dense-lattice flood fill."""
    svm: bool = True
    """Run the SVM-proof baseline."""
    plan: bool = True
    """Run the witness planner."""
    planner: str = "rrtconnect"
    """Witness planner name (``nopath.evidence.witness.PLANNERS``)."""
    self_collision: bool | None = None
    """Force self-collision on (True) or off (False); None keeps each scenario's model (the
    paper's scenarios: off)."""
    threads: int | None = None
    """numba threads (set by the caller; recorded in the stamp)."""

    def __post_init__(self) -> None:
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or self.trials < 1:
            raise InputError(f"--trials must be an integer >= 1, got {self.trials!r}")
        if self.resolution is not None and not (
            math.isfinite(self.resolution) and self.resolution > 0
        ):
            raise InputError(f"--resolution must be a number > 0, got {self.resolution!r}")
        if self.rays is not None and self.rays < 0:
            raise InputError(f"--rays must be >= 0, got {self.rays!r}")
        for flag, value in (
            ("--witness-time", self.witness_time),
            ("--svm-time", self.svm_time),
            ("--max-seconds", self.max_seconds),
        ):
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"{flag} must be a finite number of seconds > 0, got {value!r}")
        if self.max_edges < 1:
            raise InputError(f"--max-edges must be >= 1, got {self.max_edges!r}")
        if self.threads is not None and self.threads < 1:
            raise InputError(f"--threads must be >= 1, got {self.threads!r}")


@dataclass(frozen=True)
class Stat:
    """Mean and sample standard deviation of the warm trials (std 0 for one trial)."""

    mean: float
    std: float
    n: int

    @classmethod
    def of(cls, values: Sequence[float]) -> Stat:
        a = np.asarray(values, dtype=np.float64)
        std = float(np.std(a, ddof=1)) if a.size > 1 else 0.0
        return cls(float(np.mean(a)), std, int(a.size))


@dataclass(frozen=True)
class TrialResult:
    """One certify call (witness search off)."""

    seed: int
    verdict: str
    culprits: list[str]
    seed_s: float
    trace_s: float
    total_s: float
    edges: int
    fn_evals: int
    components: int
    incomplete: str | None


@dataclass(frozen=True)
class ScenarioBench:
    """Everything measured for one scenario (JSON via :meth:`to_dict`)."""

    name: str
    dof: int
    resolution: float
    rays: int
    lambda_max: float
    trials: list[TrialResult]
    cold: TrialResult
    """The first certify call on the scenario (seed 0), excluded from the statistics."""
    cold_wall_s: float
    """Wall seconds of the cold call, from the caller's side."""
    process_first: bool
    """True iff the cold call was the first certify call of the process (compilation)."""
    witness: dict | None
    """Planner result (``found``, ``time``, ``min_clearance_bound``, ``reason``), or None if
    skipped."""
    grid: dict | None
    """Dense-lattice result (``connected``, ``time``, ``vertices``; or ``error``), or None."""
    svm: dict | None
    """SVM-proof result (``proved``, ``time``, ``reason``, ...), or None if skipped."""
    flags: list[str] = field(default_factory=list)
    """Visible disagreements (see the module docstring)."""

    @property
    def verdict(self) -> str:
        """The traced verdict of trial 0 (seed 0)."""
        return self.trials[0].verdict

    @property
    def culprits(self) -> list[str]:
        return self.trials[0].culprits

    def stat(self, key: str) -> Stat:
        return Stat.of([getattr(t, key) for t in self.trials])

    def to_dict(self) -> dict:
        row = paper_row(self.name)
        ours_total = self.stat("total_s")
        return {
            "name": self.name,
            "dof": self.dof,
            "resolution": self.resolution,
            "rays": self.rays,
            "lambda_max": self.lambda_max if math.isfinite(self.lambda_max) else None,
            "verdict": self.verdict,
            "verdicts": [t.verdict for t in self.trials],
            "incomplete": sorted({t.incomplete for t in self.trials if t.incomplete}),
            "culprits": self.culprits,
            "seed_s": asdict(self.stat("seed_s")),
            "trace_s": asdict(self.stat("trace_s")),
            "total_s": asdict(ours_total),
            "edges": asdict(self.stat("edges")),
            "fn_evals": asdict(self.stat("fn_evals")),
            "cold_s": self.cold.total_s,
            "cold_wall_s": self.cold_wall_s,
            "cold_process_first": self.process_first,
            "cold": asdict(self.cold),
            "trials": [asdict(t) for t in self.trials],
            "witness": self.witness,
            "grid": self.grid,
            "svm": self.svm,
            "flags": list(self.flags),
            "paper": None if row is None else asdict(row),
            "ratio_paper_total_over_ours": (
                None if row is None or ours_total.mean <= 0 else row.total / ours_total.mean
            ),
        }


# --- measuring -----------------------------------------------------------------------------

_CERTIFY_CALLS = [0]  # certify calls made by this module in this process


class _Heartbeat:
    """Trace progress on the log every ``every`` seconds (long 5-DOF traces)."""

    def __init__(self, log: Callable[[str], None] | None, label: str, every: float = 30.0):
        self.log, self.label, self.every = log, label, every
        self.next = every

    def __call__(self, prog) -> None:
        if self.log is None or prog.elapsed < self.next:
            return
        self.next = prog.elapsed + self.every
        self.log(
            f"  {self.label}: layer {prog.layer}, {prog.edges:,} edges, "
            f"{prog.fn_evals:,} evaluations, {prog.elapsed:.0f} s"
        )


def _trial(sc, resolution, rays, seed, config, log, label) -> tuple[TrialResult, float]:
    from nopath.certificate import CertifyConfig, certify

    cfg = CertifyConfig(
        witness_time=0.0,
        max_seconds=config.max_seconds,
        max_edges=config.max_edges,
        progress=_Heartbeat(log, label),
    )
    t0 = _time.perf_counter()
    cert = certify(sc, resolution=resolution, rays=rays, seed=seed, config=cfg)
    wall = _time.perf_counter() - t0
    _CERTIFY_CALLS[0] += 1
    tm = cert.timings
    return (
        TrialResult(
            seed=seed,
            verdict=cert.traced_verdict or cert.verdict,
            culprits=list(cert.culprits),
            seed_s=float(tm["seeding"]),
            trace_s=float(tm["trace"]),
            total_s=float(tm["total"]),
            edges=int(cert.edges),
            fn_evals=int(cert.fn_evals),
            components=len(cert.components),
            incomplete=cert.incomplete,
        ),
        wall,
    )


def _witness(sc, config: BenchConfig) -> dict:
    from nopath.evidence.witness import plan

    try:
        res = plan(sc, planner=config.planner, time=config.witness_time, seed=0)
    except InputError as exc:  # OMPL missing, start/goal rejected
        return {"found": False, "time": None, "min_clearance_bound": None, "reason": str(exc)}
    return {
        "found": bool(res.found),
        "time": float(res.time),
        "min_clearance_bound": None
        if res.min_clearance_bound is None
        else float(res.min_clearance_bound),
        "waypoints": None if res.path is None else len(res.path),
        "reason": res.reason,
        "planner": res.planner,
        # the evidence: a densely re-checked path (radians / metres per joint)
        "path": None if res.path is None else res.path.tolist(),
        "checked": int(res.checked),
    }


def _grid(sc, resolution: float) -> dict:
    from nopath.evidence.grid import grid_connectivity

    t0 = _time.perf_counter()
    try:
        res = grid_connectivity(sc, resolution=resolution, seed=0)
    except InputError as exc:  # above max_vertices, or an endpoint cell fully blocked
        msg = str(exc)
        return {
            "connected": None,
            "time": _time.perf_counter() - t0,
            "vertices": None,
            "error": "too large"
            if "max_vertices" in msg
            else "cannot answer (endpoint cell blocked)",
            "detail": msg,
        }
    except MemoryError:
        return {"connected": None, "time": None, "vertices": None, "error": "out of memory"}
    return res.to_dict()


def _svm(sc, resolution: float, config: BenchConfig) -> dict:
    from nopath.evidence.svm import svm_proof

    try:
        res = svm_proof(sc, resolution=resolution, time=config.svm_time, seed=0)
    except InputError as exc:  # scikit-learn missing
        return {"proved": False, "time": None, "reason": str(exc), "path_found": False}
    return res.to_dict()


def _flags(trials: list[TrialResult], witness, grid, svm) -> list[str]:
    flags: list[str] = []
    verdict = trials[0].verdict
    if any(t.verdict == "infeasible" for t in trials) and witness and witness.get("found"):
        flags.append(ARTEFACT_FLAG)
    if grid and grid.get("connected") is not None:
        if (verdict == "infeasible" and grid["connected"]) or (
            verdict == "not_separated" and not grid["connected"]
        ):
            flags.append(
                f"{GRID_FLAG} (lattice {'connected' if grid['connected'] else 'disconnected'}, "
                f"traced {verdict})"
            )
    if len({t.verdict for t in trials}) > 1:
        flags.append("traced verdict depends on the seed: " + ", ".join(t.verdict for t in trials))
    if any(t.incomplete for t in trials):
        why = sorted({t.incomplete for t in trials if t.incomplete})
        flags.append("incomplete trace: " + ", ".join(why))
    if svm and svm.get("proved") and witness and witness.get("found"):
        flags.append("SVM proof and witness path disagree")
    if witness and witness.get("found"):
        flags.append("the paper reports infeasible: a verified path exists")
    return flags


def _answer(r: dict) -> str:
    """nopath's final answer: a verified witness path wins over any traced verdict."""
    w = r.get("witness") or {}
    return "feasible (path)" if w.get("found") else r["verdict"]


def bench_scenario(
    name_or_scenario, config: BenchConfig, log: Callable[[str], None] | None = None
) -> ScenarioBench:
    """Measure one scenario (see the module docstring); ``log`` receives progress lines."""
    from nopath.scenarios import load_scenario

    sc = load_scenario(name_or_scenario)
    res = sc.resolution if config.resolution is None else float(config.resolution)
    rays = sc.rays if config.rays is None else int(config.rays)

    first = _CERTIFY_CALLS[0] == 0
    cold, cold_wall = _trial(sc, res, rays, 0, config, log, f"{sc.name} cold")
    if log:
        log(f"  {sc.name}: cold {cold.total_s:.2f} s ({cold.verdict}, {cold.edges:,} edges)")
    trials = []
    for seed in range(config.trials):
        t, _ = _trial(sc, res, rays, seed, config, log, f"{sc.name} trial {seed}")
        trials.append(t)
        if log:
            log(f"  {sc.name}: trial {seed}: {t.verdict} in {t.total_s:.2f} s, {t.edges:,} edges")
    witness = _witness(sc, config) if config.plan else None
    if log and witness is not None:
        log(f"  {sc.name}: witness {_fmt_witness(witness)}")
    grid = _grid(sc, res) if config.grid else None
    if log and grid is not None:
        log(f"  {sc.name}: dense lattice {_fmt_grid(grid)}")
    svm = _svm(sc, res, config) if config.svm else None
    if log and svm is not None:
        log(f"  {sc.name}: SVM {_fmt_svm(svm, config.svm_time)}")
    return ScenarioBench(
        name=sc.name,
        dof=sc.dof,
        resolution=res,
        rays=rays,
        lambda_max=float(sc.lambda_max()),
        trials=trials,
        cold=cold,
        cold_wall_s=cold_wall,
        process_first=first,
        witness=witness,
        grid=grid,
        svm=svm,
        flags=_flags(trials, witness, grid, svm),
    )


def stamp(threads: int | None = None) -> dict:
    """Machine and software stamp: date, CPU model, cores, numba threads, package versions."""
    import numba

    return {
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "threads": threads if threads is not None else numba.get_num_threads(),
        "platform": platform.platform(),
        "versions": _versions(),
    }


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _versions() -> dict[str, str]:
    from importlib import metadata

    from nopath._version import __version__

    out = {"python": sys.version.split()[0], "nopath": __version__}
    for dist in ("numpy", "numba", "llvmlite", "scipy", "coal", "pin", "ompl", "scikit-learn"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def run_bench(
    names: Sequence[str] | None = None,
    config: BenchConfig | None = None,
    log: Callable[[str], None] | None = None,
    command: str | None = None,
) -> dict:
    """Benchmark ``names`` (default :func:`default_scenarios`); returns the JSON payload.

    All scenarios are loaded before anything is timed, so an unknown name fails at once.
    """
    from nopath.scenarios import load_scenario

    config = config or BenchConfig()
    names = list(dict.fromkeys(names)) if names else default_scenarios()
    if not names:
        raise InputError("no scenarios to benchmark")
    if config.plan:
        from nopath.evidence.witness import PLANNERS, planner_names

        if config.planner not in PLANNERS:
            raise InputError(
                f"unknown planner {config.planner!r}; valid planners: {', '.join(planner_names())}"
            )
    scenarios = [load_scenario(n) for n in names]
    if config.self_collision is not None:
        scenarios = [sc.with_model(self_collision=config.self_collision) for sc in scenarios]
    t0 = _time.perf_counter()
    results = []
    skipped = []
    for i, sc in enumerate(scenarios):
        if log:
            log(f"[{i + 1}/{len(scenarios)}] {sc.name} ({sc.dof} DOF): {config.trials} trial(s)")
        try:
            sc.check_endpoints()
        except InputError as exc:  # e.g. the start self-collides under a forced model
            skipped.append({"name": sc.name, "reason": str(exc)})
            if log:
                log(f"[{i + 1}/{len(scenarios)}] {sc.name}: not run: {exc}")
            continue
        r = bench_scenario(sc, config, log)
        results.append(r)
        if log:
            tot = r.stat("total_s")
            flags = f"  [{'; '.join(r.flags)}]" if r.flags else ""
            log(
                f"[{i + 1}/{len(scenarios)}] {sc.name}: {r.verdict}, total "
                f"{tot.mean:.2f} ± {tot.std:.2f} s{flags}"
            )
    return {
        "benchmark": "table1",
        "command": command,
        "units": {"time": "s", "edges": "count", "fn_evals": "configurations"},
        "config": asdict(config),
        "stamp": stamp(config.threads),
        "paper_hardware": PAPER_HARDWARE,
        "wall_s": _time.perf_counter() - t0,
        "scenarios": [r.to_dict() for r in results],
        "skipped": skipped,
    }


# --- rendering -----------------------------------------------------------------------------


def _pm(s: dict) -> str:
    return f"{s['mean']:.2f}" if s["n"] < 2 else f"{s['mean']:.2f}±{s['std']:.2f}"


def _fmt_witness(w: dict | None) -> str:
    if w is None:
        return "—"
    if w.get("found"):
        return f"path in {w['time']:.2f} s, clearance >= {w['min_clearance_bound']:.3g} m"
    if w.get("time") is None:  # the planner did not run (OMPL missing, ...)
        return f"not run ({w.get('reason')})"
    return f"no path in {w['time']:.1f} s"


def _fmt_grid(g: dict | None) -> str:
    if g is None:
        return "—"
    if g.get("connected") is None:
        return g.get("error", "failed")
    word = "connected" if g["connected"] else "disconnected"
    return f"{word}, {g['time']:.2f} s, {g['vertices']:,} vertices"


def _fmt_svm(s: dict | None, budget: float) -> str:
    if s is None:
        return "—"
    if s.get("proved"):
        return f"proof in {s['time']:.2f} s"
    if s.get("path_found"):
        return f"path found in {s['time']:.2f} s"
    spent = s.get("time")
    if spent is not None and spent > budget:  # a stage in progress finishes past the budget
        return f"no proof in {budget:g} s (stopped at {spent:.1f} s)"
    return f"no proof in {budget:g} s"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


def format_markdown(payload: dict) -> str:
    """The Markdown table of a :func:`run_bench` payload, beside the paper's Table I."""
    st = payload["stamp"]
    cfg = payload["config"]
    v = st["versions"]
    lines = [
        "# nopath Table I benchmark",
        "",
        f"- date: {st['date']}",
        f"- machine: {st['cpu']} ({st['cpu_count']} cores), numba threads: {st['threads']}",
        "- versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
        f"- trials: {cfg['trials']} warm (seeds 0..{cfg['trials'] - 1}), witness off; cold = the "
        "first certify call on the scenario (process-first marked *), excluded from the stats",
        f"- witness: {cfg['planner']} with {cfg['witness_time']:g} s; SVM budget "
        f"{cfg['svm_time']:g} s; certify budget {cfg['max_seconds']:g} s and "
        f"{cfg.get('max_edges', 50_000_000):.3g} edges",
        f"- paper columns: Table I of the paper, {payload['paper_hardware']}; "
        "ratio = paper total / our total",
        "- collision model: "
        + {
            None: "each scenario's own (the paper's: no self-collision)",
            True: "self-collision forced on",
            False: "self-collision forced off",
        }[cfg.get("self_collision")],
    ]
    if payload.get("command"):
        lines.append(f"- command: `{payload['command']}`")
    lines += [
        "",
        "| scenario | DOF | λ | answer | verdict (traced) | culprits | witness | dense lattice "
        "| SVM | seed (s) | trace (s) | total (s) | edges | fn evals | cold (s) "
        "| paper tracing | paper seed | paper total | paper SVM | ratio | flags |",
        "|" + "---|" * 21,
    ]
    for r in payload["scenarios"]:
        p = r["paper"]
        verdicts = r["verdicts"]
        verdict = r["verdict"]
        if len(set(verdicts)) > 1:
            verdict += f" ({verdicts.count(r['verdict'])}/{len(verdicts)})"
        cold = f"{r['cold_s']:.2f}" + ("*" if r["cold_process_first"] else "")
        ratio = r["ratio_paper_total_over_ours"]
        flags = "; ".join(f"**{f}**" for f in r["flags"])
        cells = [
            r["name"],
            str(r["dof"]),
            f"{r['resolution']:g}",
            _answer(r),
            f"**{verdict}**" if r["flags"] else verdict,
            ", ".join(r["culprits"]) or "—",
            _fmt_witness(r["witness"]),
            _fmt_grid(r["grid"]),
            _fmt_svm(r["svm"], cfg["svm_time"]),
            _pm(r["seed_s"]),
            _pm(r["trace_s"]),
            _pm(r["total_s"]),
            f"{r['edges']['mean']:,.0f}",
            f"{r['fn_evals']['mean']:,.0f}",
            cold,
            "—" if p is None else f"{p['tracing']:.2f}±{p['tracing_std']:.2f}",
            "—" if p is None else f"{p['seed']:.2f}",
            "—" if p is None else f"{p['total']:.2f}±{p['total_std']:.2f}",
            "—" if p is None else f"{p['svm']:.2f}±{p['svm_std']:.2f}",
            # A trace stopped by its budget makes our total a lower bound: the ratio an upper one.
            "—" if ratio is None else ("≤" if r["incomplete"] else "") + f"{ratio:.2f}",
            flags or "—",
        ]
        lines.append("| " + " | ".join(_cell(c) for c in cells) + " |")
    flagged = [(r["name"], f) for r in payload["scenarios"] for f in r["flags"]]
    if flagged:
        lines += ["", "Flags:", ""] + [f"- **{n}**: {f}" for n, f in flagged]
    skipped = payload.get("skipped") or []
    if skipped:
        lines += ["", "Not run:", ""] + [f"- **{s['name']}**: {s['reason']}" for s in skipped]
    return "\n".join(lines) + "\n"


def write_outputs(payload: dict, out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``<out_dir>/table1.json`` and ``<out_dir>/table1.md``; returns both paths."""
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {out}: cannot create directory ({exc.strerror or exc})") from None
    jpath, mpath = out / "table1.json", out / "table1.md"
    jpath.write_text(json.dumps(payload, indent=2) + "\n")
    mpath.write_text(format_markdown(payload))
    return jpath, mpath


# --- command line --------------------------------------------------------------------------
