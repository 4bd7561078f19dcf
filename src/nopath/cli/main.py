"""The ``nopath`` command line: thin argument parsing over the public API.

Every user mistake becomes one line on stderr and exit status 2 (never a traceback).
"""

from __future__ import annotations

import argparse
import json
import sys
import textwrap
import time

import numpy as np

from nopath._version import __version__
from nopath.cli._files import check_output as _check_output
from nopath.cli._first_run import announce_first_run
from nopath.cli._scene import add_scene_arguments, apply_scene
from nopath.errors import InputError


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="nopath",
        description=(
            "Certify that a robot arm cannot reach a goal configuration without collision, "
            "and name the obstacles that cause it."
        ),
    )
    parser.add_argument("--version", action="version", version=f"nopath {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    _add_certify(sub)
    _add_plan(sub)
    _add_plot(sub)
    _add_explain(sub)
    _add_bench(sub)
    _add_batch(sub)
    _add_verify(sub)
    _add_view(sub)
    _add_report(sub)
    _add_mbm(sub)
    p = sub.add_parser("scenarios", help="list the built-in scenarios")
    p.set_defaults(handler=_cmd_scenarios)
    return parser


def _add_certify(sub) -> None:
    p = sub.add_parser(
        "certify",
        help="decide whether the goal is reachable; if not, name the culprit obstacles",
        description=(
            "Trace the C-space obstacle boundary from the start-goal segment and decide "
            "separation by crossing parity. SCENARIO is a built-in name or a scenario file."
        ),
    )
    p.add_argument("scenario", metavar="SCENARIO")
    add_scene_arguments(p)
    p.add_argument(
        "--resolution",
        default=None,
        metavar="LAMBDA|auto",
        help="lattice resolution (default: the scenario's); 'auto' refines from twice the "
        "scenario's until a path, a proof or the budget",
    )
    p.add_argument(
        "--rays", type=int, default=None, help="rays per inside midpoint (default: the scenario's)"
    )
    p.add_argument(
        "--seed", type=int, default=0, help="random seed (lattice offset, rays); default 0"
    )
    p.add_argument("--max-edges", type=int, default=50_000_000, help="edge budget (default 5e7)")
    p.add_argument(
        "--max-seconds", type=float, default=float("inf"), help="time budget for tracing"
    )
    p.add_argument(
        "--max-memory",
        type=float,
        default=None,
        metavar="GB",
        help="memory budget of the tracer in GB (default: half of the physical memory)",
    )
    p.add_argument("--json", action="store_true", help="print the certificate as JSON")
    p.add_argument("--plot", metavar="FILE", help="write the C-space picture (2-DOF) to FILE (PNG)")
    p.add_argument(
        "--path",
        metavar="FILE",
        help="write the verified path of a feasible answer to FILE: CSV (a header of joint "
        "names, one waypoint per row) or, for FILE.json, JSON",
    )
    p.add_argument(
        "--witness-time",
        type=float,
        default=3.0,
        help="seconds of witness-path search with OMPL (0 disables; default 3)",
    )
    p.add_argument(
        "--planner", default="rrtconnect", help="witness planner: prm, rrt or rrtconnect"
    )
    p.add_argument("--quiet", action="store_true", help="no progress line on stderr")
    p.add_argument(
        "--explain",
        action="store_true",
        help="after an infeasible answer, search the smallest obstacle sets to remove",
    )
    p.add_argument(
        "--explain-time", type=float, default=60.0, help="seconds for that search (default 60)"
    )
    from nopath.cli.explain import add_how_much_arguments

    add_how_much_arguments(p, after="--explain", tolerance=False)
    p.add_argument(
        "--prove",
        action="store_true",
        help="after an infeasible answer, search for a proof that holds at every resolution",
    )
    p.add_argument(
        "--proof",
        metavar="FILE",
        help="like --prove, and write the proof to FILE for 'nopath verify' (a zip archive of "
        "a JSON header and compressed arrays; FILE.proof.npz, say)",
    )
    p.add_argument(
        "--proof-time", type=float, default=60.0, help="seconds for the proof search (default 60)"
    )
    p.add_argument(
        "--witness-unresolved",
        type=float,
        default=15.0,
        metavar="SECONDS",
        help="seconds of certificate-guided witness search after a trace that separates "
        "nothing (0 disables; default 15)",
    )
    p.set_defaults(handler=_cmd_certify)


def _resolution(text: str | None):
    """``--resolution``: None, ``"auto"`` or a number > 0 (InputError otherwise: one line)."""
    if text is None or text == "auto":
        return text
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"--resolution: expected a number or 'auto', got {text!r}") from None
    if not (value > 0 and value < float("inf")):
        raise InputError(f"--resolution must be a number > 0 or 'auto', got {text!r}")
    return value


def _add_plan(sub) -> None:
    p = sub.add_parser(
        "plan",
        help="search for a witness path with OMPL (needs nopath[plan])",
        description=(
            "Search for a collision-free path with OMPL and re-check it densely with nopath's "
            "own signed distance; a reported path is a proof of feasibility. Failing to find "
            "one proves nothing."
        ),
    )
    p.add_argument("scenario", metavar="SCENARIO")
    p.add_argument("--planner", default="rrtconnect", help="prm, rrt or rrtconnect (default)")
    p.add_argument(
        "--time",
        type=float,
        default=10.0,
        help="planning budget in seconds, run as restarts of 1, 2, 4, ... s with new seeds",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed; default 0")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(handler=_cmd_plan)


def _add_plot(sub) -> None:
    from nopath.cli.plot import add_plot_arguments, run_plot_command

    p = sub.add_parser(
        "plot",
        help="draw the workspace (culprits red) and C-space pictures (needs nopath[plot])",
        description="Certify SCENARIO once and draw the robot at start and goal among the "
        "obstacles (culprits in red) and the traced C-space boundary.",
    )
    add_plot_arguments(p)
    p.set_defaults(handler=run_plot_command)


def _add_explain(sub) -> None:
    from nopath.cli.explain import add_explain_arguments, run_explain_command

    p = sub.add_parser(
        "explain",
        help="which obstacles to remove: the smallest sets that restore a path, each proven",
        description="Certify SCENARIO, then search the inclusion-minimal obstacle sets whose "
        "removal restores a path (smallest first, up to --max-size): each sufficient set comes "
        "with a verified path, each insufficient one with a re-certified separation.",
    )
    add_explain_arguments(p)
    p.set_defaults(handler=run_explain_command)


def _add_bench(sub) -> None:
    from nopath.cli.bench import add_bench_arguments, run_bench_command

    p = sub.add_parser(
        "bench",
        help="the paper's Table I benchmark, side by side with the paper's figures",
        description="Certify each scenario over several seeds and run the witness planner, "
        "the dense-lattice flood fill and the SVM proof beside it, in one process; writes "
        "table1.json and table1.md.",
    )
    add_bench_arguments(p)
    p.set_defaults(handler=run_bench_command)


def _add_verify(sub) -> None:
    from nopath.cli.verify import add_verify_arguments, run_verify_command

    p = sub.add_parser(
        "verify",
        help="re-check a proof file independently (coal; exit 0 when it holds, 1 when not)",
        description="Re-check an infeasibility proof written by 'nopath certify --proof FILE' "
        "from the file and the scenario alone: lattice, refinement, kinematics and lever arms "
        "recomputed, every distance from coal (needs nopath[verify]). Exit status 0 when the "
        "proof holds, 1 when a check fails, 2 on bad input.",
    )
    add_verify_arguments(p)
    p.set_defaults(handler=run_verify_command)


def _add_view(sub) -> None:
    from nopath.cli.view import add_view_arguments, run_view_command

    p = sub.add_parser(
        "view",
        help="the answer in 3-D in your browser: culprits red, path, removal sets (nopath[view])",
        description="Certify TARGET (a scenario, or read a certificate JSON) and serve a live "
        "3-D view on a local port: the robot's collision solids at start and goal, obstacles "
        "named (culprits red), the motion on a timeline, each removal set as a toggle, and the "
        "traced boundary as a point cloud over any three joints. Needs nopath[view] (viser).",
    )
    add_view_arguments(p)
    p.set_defaults(handler=run_view_command)


def _add_report(sub) -> None:
    from nopath.cli.view import add_report_arguments, run_report_command

    p = sub.add_parser(
        "report",
        help="one self-contained HTML file of the answer: 3-D scene, boundary, text, removals",
        description="Certify TARGET (a scenario, or read a certificate JSON) and write one HTML "
        "file that opens offline from file:// : the orbitable 3-D scene with the motion "
        "animated, removal sets as toggles, the traced boundary in 3-D, the certificate's text "
        "and the removal table.",
    )
    add_report_arguments(p)
    p.set_defaults(handler=run_report_command)


def _add_mbm(sub) -> None:
    from nopath.cli.mbm import add_mbm_arguments, run_mbm_command

    p = sub.add_parser(
        "mbm",
        help="MotionBenchMaker problems as nopath scenarios (IK goals; narrowed variants)",
        description="Sample scenes of a MotionBenchMaker family with its variation file, solve "
        "each goal query by inverse kinematics (pinocchio), and write each problem as a nopath "
        "scenario plus a line of queries.jsonl; with narrowed or tight variants (a panel "
        "across the opening with the smallest hole that keeps the goal free: narrowed when the "
        "hand cannot pass it straight, else tight) and their wide-hole controls.",
    )
    add_mbm_arguments(p)
    p.set_defaults(handler=run_mbm_command)


def _add_batch(sub) -> None:
    from nopath.cli.batch import add_batch_arguments, run_batch_command

    p = sub.add_parser(
        "batch",
        help="many start/goal queries of one scenario: one trace, one certificate per line",
        description="Certify every query of QUERIES (JSON Lines: id, start, goal) against "
        "SCENARIO, tracing each boundary component once for all of them; appends one JSON "
        "certificate per line to RESULTS and skips the ids already there (resumable). "
        "--dask or --workers spread the queries over a Dask cluster (nopath[dask]).",
    )
    add_batch_arguments(p)
    p.set_defaults(handler=run_batch_command)


class _Progress:
    """Progress on stderr: the trace's layers (rate-limited; silent for short runs) and a line
    as each long stage starts (witness search, proof search)."""

    def __init__(self, across: int | None = None) -> None:
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.tty = sys.stderr.isatty()
        self.shown = False
        self.across = across  # lattice layers across the joint box: a scale for the layers
        self.frontiers: list[int] = []  # edges per layer so far

    def __call__(self, prog) -> None:
        self.frontiers.append(int(prog.frontier))
        now = time.perf_counter() - self.t0
        if now < 1.0 or now - self.last < (0.5 if self.tty else 5.0):
            return
        self.last = now
        scale = f" (the joint box is ~{self.across} layers across)" if self.across else ""
        msg = (
            f"tracing: layer {prog.layer}{scale}, {prog.edges:,} edges "
            f"(+{prog.frontier:,} in the last layer{self._outlook()}), "
            f"{prog.fn_evals:,} evaluations, {now:.1f} s"
        )
        self._show(msg)

    def _outlook(self) -> str:
        """Where the layers are going: growing, or shrinking at a rate that gives an estimate
        of the layers left (the frontier's decline over the last few layers, extrapolated)."""
        f = self.frontiers[-4:]
        if len(f) < 4:
            return ""
        if f[-1] >= f[0]:
            return "; still growing"
        drop = (f[0] - f[-1]) / (len(f) - 1)
        return f"; shrinking, ~{max(1, round(f[-1] / drop))} layers to go at this rate"

    def stage(self, msg: str) -> None:
        """A stage starts, or a long one moves on: shown at once (then rate-limited)."""
        now = time.perf_counter() - self.t0
        if self.tty or now - self.last >= 2.0 or not msg.startswith("proof: "):
            self.last = now
            self._show(f"{msg}, {now:.1f} s")

    def _show(self, msg: str) -> None:
        end = "\r" if self.tty else "\n"
        print(msg[:120].ljust(120) if self.tty else msg, end=end, file=sys.stderr, flush=True)
        self.shown = True

    def close(self) -> None:
        if self.shown and self.tty:
            print(" " * 120, end="\r", file=sys.stderr, flush=True)


def _layers_across(sc, resolution) -> int | None:
    """Lattice layers across the scenario's joint box (its diagonal over the step)."""
    try:
        lam = float(sc.resolution if resolution in (None, "auto") else resolution)
        if not (lam > 0 and np.isfinite(lam)):
            return None  # certify refuses it, naming the option
        return max(1, round(float(np.linalg.norm(sc.upper - sc.lower)) / lam))
    except (TypeError, ValueError):
        return None


def _cmd_certify(args) -> int:
    from nopath.certificate import CertifyConfig, certify
    from nopath.cli.report import format_certificate
    from nopath.scenarios import load_scenario

    if args.max_edges < 1:
        raise InputError(f"--max-edges must be >= 1, got {args.max_edges}")
    if not args.max_seconds > 0:
        raise InputError(f"--max-seconds must be > 0, got {args.max_seconds}")
    if args.max_memory is not None and not args.max_memory > 0:
        raise InputError(f"--max-memory must be > 0 (GB), got {args.max_memory}")
    for flag, path in (("--proof", args.proof), ("--plot", args.plot), ("--path", args.path)):
        if path:
            _check_output(flag, path)
    sc = apply_scene(load_scenario(args.scenario), args)
    if args.plot and sc.dof != 2:
        raise InputError(f"--plot draws the C-space of 2-DOF scenarios; {sc.name} has {sc.dof} DOF")
    if args.plot:
        from nopath.viz.plots import require_matplotlib

        require_matplotlib()
    progress = None if (args.json or args.quiet) else _Progress(_layers_across(sc, args.resolution))
    from nopath.evidence.witness import PLANNERS, planner_names

    if args.planner not in PLANNERS:
        raise InputError(
            f"unknown planner {args.planner!r}; valid planners: {', '.join(planner_names())}"
        )
    if not args.witness_time >= 0:
        raise InputError(f"--witness-time must be >= 0, got {args.witness_time}")
    if not args.witness_unresolved >= 0:
        raise InputError(f"--witness-unresolved must be >= 0, got {args.witness_unresolved}")
    if not args.proof_time > 0:
        raise InputError(f"--proof-time must be > 0, got {args.proof_time}")
    if not args.explain_time > 0:
        raise InputError(f"--explain-time must be > 0, got {args.explain_time}")
    if args.how_much and not args.explain:
        raise InputError("--how-much sizes the removal sets of --explain: add --explain")
    if args.how_much and not args.how_much_time > 0:
        raise InputError(f"--how-much-time must be > 0, got {args.how_much_time}")
    announce_first_run(args)
    config = CertifyConfig(
        max_edges=args.max_edges,
        max_seconds=args.max_seconds,
        max_memory_bytes=None if args.max_memory is None else int(args.max_memory * 2**30),
        stream=bool(args.plot),
        progress=progress,
        stage=None if progress is None else progress.stage,
        witness_time=args.witness_time,
        witness_planner=args.planner,
        witness_unresolved=args.witness_unresolved,
        prove=bool(args.prove or args.proof),
        proof_time=args.proof_time,
    )
    cert = certify(
        sc, resolution=_resolution(args.resolution), rays=args.rays, seed=args.seed, config=config
    )
    proof_msg = _write_proof(args.proof, cert, sc) if args.proof else None
    path_msg = _write_path(args.path, cert, sc) if args.path else None
    if progress is not None:
        progress.close()
    plot_msg = None
    if args.plot:
        from nopath.viz.plots import plot_cspace_2d

        try:
            plot_cspace_2d(sc, cert, args.plot)
            plot_msg = f"C-space picture written to {args.plot}"
        except OSError as exc:  # the folder went away or filled up while certifying
            plot_msg = f"Could not write the C-space picture to {args.plot}: {exc}"
    exp, adjustments = None, None
    if args.explain and cert.verdict == "infeasible":
        from nopath.removal import explain
        from nopath.removal.adjust import adjust_sufficient

        exp = explain(sc, certificate=cert, time=args.explain_time, seed=args.seed)
        if args.how_much:
            adjustments = adjust_sufficient(
                sc,
                exp,
                time=args.how_much_time,
                seed=args.seed,
                resolution=cert.resolution,
                progress=None if (args.json or args.quiet) else _stderr_line,
            )
    if args.json:
        d = cert.to_dict()
        if exp is not None:
            d["explanation"] = exp.to_dict()
            if adjustments is not None:
                d["explanation"]["how_much"] = [a.to_dict() for a in adjustments]
        print(json.dumps(d, indent=2))
    else:
        print(format_certificate(cert, title=sc.name))
        if exp is not None:
            from nopath.cli.explain import format_explanation, format_how_much

            print("\nWhat to change\n" + format_explanation(exp))
            if adjustments is not None:
                print("\n" + format_how_much(adjustments))
        if plot_msg:
            print(f"\n{plot_msg}")
        if proof_msg:
            print(f"\n{proof_msg}")
    if path_msg:
        print(f"\n{path_msg}", file=sys.stderr if args.json else sys.stdout)
    return EXIT_CODES.get(cert.verdict, 0)


def _stderr_line(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


#: ``nopath certify``'s exit status per verdict (2: bad input, 130: interrupted).
EXIT_CODES = {"infeasible": 0, "feasible": 3, "not_separated": 4, "unknown": 5}


def _write_path(path: str, cert, scenario) -> str:
    """Write the verified path of a feasible answer (CSV, or JSON for ``*.json``); the sentence
    to print."""
    import csv

    from nopath._atomic import atomic_path

    if cert.verdict != "feasible" or cert.path is None:
        return f"No path written to {path}: the answer is {cert.verdict.replace('_', ' ')}."
    names = list(scenario.robot.joint_names)
    rows = [[float(v) for v in q] for q in cert.path]
    w = cert.witness or {}
    try:
        with atomic_path(path) as tmp, tmp.open("w", newline="") as fh:
            if path.lower().endswith(".json"):
                doc = {
                    "problem": cert.problem,
                    "joints": names,
                    "waypoints": rows,
                    "clearance_bound_m": w.get("min_clearance_bound"),
                    "note": "waypoints joined by straight segments (the short way round "
                    "continuous joints), every one re-checked densely",
                }
                json.dump(doc, fh, indent=1)
            else:
                out = csv.writer(fh)
                out.writerow(names)
                out.writerows(rows)
    except OSError as exc:  # the folder went away or filled up while certifying
        return f"Could not write the path to {path}: {exc}"
    return f"Path ({len(rows)} waypoints) written to {path}"


def _write_proof(path: str, cert, scenario) -> str:
    """Write the certificate's proof to ``path``; the sentence to print."""
    if cert.proof is None or not cert.proof.proven:
        why = "the answer is not infeasible" if cert.proof is None else cert.proof.failed
        return f"No proof written to {path}: {why}."
    from nopath.proof.export import write_proof

    try:
        write_proof(path, cert.proof, scenario)
    except OSError as exc:  # the folder went away or filled up while certifying
        return f"Could not write the proof to {path}: {exc}"
    return f"Proof written to {path}; check it independently with: nopath verify {path}"


def _cmd_plan(args) -> int:
    from nopath.evidence.witness import plan_attempts
    from nopath.scenarios import as_problem

    res, attempts = plan_attempts(
        as_problem(args.scenario), planner=args.planner, time=args.time, seed=args.seed
    )
    tries = "1 attempt" if attempts == 1 else f"{attempts} attempts with new seeds"
    if args.json:
        print(json.dumps({**res.to_dict(), "attempts": attempts}, indent=2))
    elif res.found:
        print(
            f"FEASIBLE: {res.planner} found a path of {len(res.path)} waypoints in "
            f"{res.time:.2f} s ({tries})\nThe dense re-check with nopath's signed distance passed "
            f"({res.checked:,} configurations, clearance at least {res.min_clearance_bound:.4g} m)."
        )
    else:
        print(
            f"NO PATH FOUND by {res.planner} within {args.time:g} s ({tries}; last: "
            f"{res.reason}).\n"
            "This is not a proof of infeasibility: run 'nopath certify' for a certificate."
        )
    return 0


def _cmd_scenarios(args) -> int:
    from nopath.scenarios import builtin_names, load_scenario

    for name in builtin_names():
        try:
            sc = load_scenario(name)
        except InputError as exc:  # a built-in whose robot an extra installs
            why = str(exc).split("Install it with ", 1)[-1].split(", or give", 1)[0]
            print(f"{name:<18s} unavailable here: {why}")
            continue
        print(f"{name:<18s} {sc.dof} DOF, resolution {sc.resolution:g}")
        for line in textwrap.wrap(sc.description, 88):
            print(f"    {line}")
        if sc.cost:
            for k, line in enumerate(textwrap.wrap(f"cost: {sc.cost}", 88)):
                print(f"    {line}" if k == 0 else f"      {line}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``nopath`` console script; returns the process exit status."""
    parser = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.handler(args)
    except InputError as exc:
        print(f"nopath: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into `head` and the like
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("nopath: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
