"""``nopath view`` (the live 3-D view, viser) and ``nopath report`` (one self-contained HTML file).

TARGET is a built-in scenario, a scenario file, or a certificate JSON written by
``nopath certify --json`` (its scenario found by its ``problem`` name, or given with
``--scenario``). A scenario is certified here (traced points kept for the C-space view), and the
removal sets of an infeasible answer are searched for ``--explain-time`` seconds. A certificate
JSON is checked against its scenario and traced again at its own resolution and seed, for the
boundary points it does not hold; an answer that differs is refused.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from nopath.errors import InputError


def add_target_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments shared by ``view`` and ``report``."""
    p.add_argument(
        "target",
        metavar="TARGET",
        help="built-in scenario, scenario file, or certificate JSON (nopath certify --json)",
    )
    p.add_argument(
        "--scenario",
        metavar="SCENARIO",
        help="the scenario a certificate JSON answers (default: its 'problem' name)",
    )
    from nopath.cli._scene import add_scene_arguments

    add_scene_arguments(p)
    p.add_argument("--resolution", type=float, help="lattice resolution (default: the scenario's)")
    p.add_argument("--seed", type=int, default=0, help="lattice offset seed (default 0)")
    p.add_argument(
        "--max-seconds",
        type=float,
        default=600.0,
        help="budget of the trace in seconds (default 600)",
    )
    p.add_argument(
        "--explain-time",
        type=float,
        default=20.0,
        help="seconds for the removal search of an infeasible answer (default 20; 0: none)",
    )
    from nopath.cli.explain import add_how_much_arguments

    add_how_much_arguments(p, time=60.0, tolerance=False)
    p.add_argument(
        "--quiet", action="store_true", help="no progress messages on stderr (errors only)"
    )


def add_view_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``nopath view``."""
    add_target_arguments(p)
    p.add_argument("--host", default="127.0.0.1", help="interface to serve on (default loopback)")
    p.add_argument("--port", type=int, default=8080, help="port (default 8080; 0: a free one)")


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    """Arguments of ``nopath report``."""
    add_target_arguments(p)
    p.add_argument("-o", "--out", required=True, metavar="FILE", help="the HTML file to write")


class _Say:
    """Progress on stderr: what is being done, with the seconds so far."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet
        self.t0 = time.perf_counter()

    def __call__(self, msg: str) -> None:
        if not self.quiet:
            dt = time.perf_counter() - self.t0
            print(f"[{dt:5.1f} s] {msg}", file=sys.stderr, flush=True)


def _read_certificate(path: Path) -> dict:
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read ({exc})") from exc
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from exc
    if not isinstance(d, dict) or "verdict" not in d or "problem" not in d:
        raise InputError(
            f"{path}: not a certificate (no 'verdict' and 'problem'); "
            "'nopath certify SCENARIO --json > FILE' writes one"
        )
    _check_certificate(d, path)
    return d


#: The verdicts a certificate file may hold.
_VERDICTS = ("infeasible", "feasible", "not_separated", "unknown")


def _check_certificate(d: dict, path) -> None:
    """InputError naming the file and the field for a certificate dict whose fields the views
    read with the wrong type (a certificate file is untrusted input)."""
    from nopath._validate import finite_number

    def bad(field: str, why: str):
        raise InputError(f"{path}: certificate field {field}: {why}")

    if d["verdict"] not in _VERDICTS:
        bad("verdict", f"must be one of {', '.join(_VERDICTS)}, got {d['verdict']!r}")
    if d.get("traced_verdict") not in (None, *_VERDICTS):
        bad("traced_verdict", f"must be a verdict, got {d['traced_verdict']!r}")
    if not isinstance(d["problem"], str) or not d["problem"]:
        bad("problem", "must be a scenario name")
    culprits = d.get("culprits", [])
    if not (isinstance(culprits, list) and all(isinstance(c, str) for c in culprits)):
        bad("culprits", "must be a list of names")
    res = d.get("resolution")
    if res is not None and not (finite_number(res) and res > 0):
        bad("resolution", f"must be a finite number > 0, got {res!r}")
    for key in ("lambda_max", "lambda_max_sampled", "circumradius"):
        if d.get(key) is not None and not finite_number(d[key]):
            bad(key, f"must be a finite number, got {d[key]!r}")
    for key in ("edges", "fn_evals", "rays"):
        v = d.get(key)
        if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 0):
            bad(key, f"must be an integer >= 0, got {v!r}")
    seed = d.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        bad("seed", f"must be an integer >= 0, got {seed!r}")
    if d.get("incomplete") is not None and not isinstance(d["incomplete"], str):
        bad("incomplete", "must be a reason code")
    comps = d.get("components", [])
    if not (isinstance(comps, list) and all(isinstance(c, dict) for c in comps)):
        bad("components", "must be a list of mappings")
    timings = d.get("timings", {})
    if not isinstance(timings, dict):
        bad("timings", "must be a mapping")
    notes = d.get("notes", [])
    if not (isinstance(notes, list) and all(isinstance(n, dict) for n in notes)):
        bad("notes", "must be a list of mappings")
    for key in ("proof", "explanation", "witness", "model"):
        if d.get(key) is not None and not isinstance(d[key], dict):
            bad(key, "must be a mapping")


def _names(names) -> str:
    return ", ".join(map(str, names or [])) or "none"


def _is_certificate_file(target: str) -> bool:
    p = Path(target)
    if p.suffix.lower() == ".json":
        return True
    if not p.is_file():
        return False
    try:
        with p.open("rb") as f:
            return f.read(64).lstrip().startswith(b"{")
    except OSError:
        return False


def _json_text(cert: dict, path: str) -> str:
    from nopath.certificate.summary import headline, summary_rows

    lines = [f"{cert.get('problem')}: {headline(cert)}  (from the certificate {path})", ""]
    lines += [f"  {k:<16s}{v}" for k, v in summary_rows(cert).items() if k != "verdict"]
    for n in cert.get("notes") or []:
        if isinstance(n, dict) and n.get("message"):
            lines.append(f"  {'note':<16s}{n['message']}")
    return "\n".join(lines)


def load_target(args, say) -> dict:
    """What the two commands show: scenario, certificate dict, traced certificate, explanation
    and text (see the module docstring)."""
    from nopath.certificate import CertifyConfig, certify
    from nopath.cli.report import format_certificate
    from nopath.scenarios import load_scenario
    from nopath.viz.scene3d import check_matches

    if args.resolution is not None and not args.resolution > 0:
        raise InputError(f"--resolution must be > 0, got {args.resolution}")
    if not args.max_seconds > 0:
        raise InputError(f"--max-seconds must be > 0, got {args.max_seconds}")
    if not args.explain_time >= 0:
        raise InputError(f"--explain-time must be >= 0, got {args.explain_time}")
    if args.how_much and not (args.how_much_time > 0 and args.explain_time > 0):
        raise InputError("--how-much needs --how-much-time > 0 and the removal search on")
    if _is_certificate_file(args.target):
        path = Path(args.target)
        if not path.is_file():
            raise InputError(f"certificate {args.target}: no such file")
        cert = _read_certificate(path)
        name = args.scenario or str(cert.get("problem"))
        say(
            f"loading scenario {name}" + ("" if args.scenario else " (the certificate's 'problem')")
        )
        try:
            from nopath.cli._scene import apply_scene

            sc = apply_scene(load_scenario(name), args)
        except InputError as exc:
            raise InputError(
                f"{path}: cannot load its scenario {name!r} ({exc}); give it with --scenario"
            ) from exc
        check_matches(sc, cert)
        try:
            resolution, seed = float(cert["resolution"]), int(cert.get("seed", 0))
            rays = int(cert["rays"]) if cert.get("rays") else None
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"{path}: 'resolution', 'seed' and 'rays' must be numbers") from exc
        say(f"tracing again at resolution {resolution:g}, seed {seed} (for the boundary points)")
        traced = certify(
            sc,
            resolution=resolution,
            seed=seed,
            rays=rays,
            config=CertifyConfig(stream=True, witness_time=0, max_seconds=args.max_seconds),
        )
        said = cert.get("traced_verdict") or cert.get("verdict")
        if said in ("infeasible", "not_separated") and traced.verdict in (
            "infeasible",
            "not_separated",
        ):
            if traced.verdict != said or (
                said == "infeasible" and set(traced.culprits) != set(cert.get("culprits") or [])
            ):
                raise InputError(
                    f"{path}: it says {said} (culprits {_names(cert.get('culprits'))}), "
                    f"but tracing scenario {sc.name} at its resolution and seed gives "
                    f"{traced.verdict} (culprits {_names(traced.culprits)}): the "
                    "certificate answers another scene, or another version of nopath wrote it"
                )
        return {
            "scenario": sc,
            "certificate": cert,
            "traced": traced,
            "explanation": cert.get("explanation"),
            "adjustments": (cert.get("explanation") or {}).get("how_much"),
            "text": _json_text(cert, str(path)),
            "explained": cert.get("explanation") is not None,
        }
    from nopath.cli._scene import apply_scene

    say(f"loading scenario {args.target}")
    sc = apply_scene(load_scenario(args.target), args)
    say(f"certifying {sc.name} ({sc.dof} DOF); the first run compiles nopath's kernels")
    cert = certify(
        sc,
        resolution=args.resolution,
        seed=args.seed,
        config=CertifyConfig(stream=True, max_seconds=args.max_seconds),
    )
    say(
        f"{cert.verdict.replace('_', ' ')}"
        + (f"; culprits {', '.join(cert.culprits)}" if cert.culprits else "")
    )
    exp = None
    if cert.verdict == "infeasible" and args.explain_time > 0:
        from nopath.removal import explain

        say(f"searching removal sets for up to {args.explain_time:g} s")
        exp = explain(sc, certificate=cert, time=args.explain_time, seed=args.seed)
        say(
            f"removal search: {len(exp.sufficient)} sufficient, {len(exp.insufficient)} not "
            f"enough, {len(exp.undecided)} undecided"
        )
    adjustments = None
    if exp is not None and args.how_much:
        from nopath.removal.adjust import adjust_sufficient

        say(f"how much: up to {args.how_much_time:g} s for each of {len(exp.sufficient)} sets")
        adjustments = adjust_sufficient(
            sc,
            exp,
            time=args.how_much_time,
            seed=args.seed,
            resolution=cert.resolution,
            progress=say,
        )
    return {
        "scenario": sc,
        "certificate": cert,
        "traced": cert,
        "explanation": exp,
        "adjustments": adjustments,
        "text": format_certificate(cert, title=sc.name),
        "explained": exp is not None,
    }


def _build(args, say):
    from nopath.viz.scene3d import build_view

    t = load_target(args, say)
    say("building the 3-D scene (robot collision solids, obstacles, motions, boundary points)")
    view = build_view(
        t["scenario"],
        t["certificate"],
        traced=t["traced"],
        explanation=t["explanation"],
        text=t["text"],
        seed=args.seed,
        adjustments=t.get("adjustments"),
    )
    return t, view


def _cspace_png(t, say) -> bytes | None:
    """The C-space picture of ``nopath plot``, when matplotlib is installed (else None)."""
    import importlib.util
    import tempfile

    if importlib.util.find_spec("matplotlib") is None:
        say("no C-space picture: matplotlib is not installed (pip install 'nopath[plot]')")
        return None
    from nopath.viz.plots import plot_cspace_2d, plot_cspace_projection

    sc, traced = t["scenario"], t["traced"]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "cspace.png"
        if sc.dof == 2:
            plot_cspace_2d(sc, traced, out)
        else:
            plot_cspace_projection(sc, traced, out)
        return out.read_bytes()


def run_report_command(args) -> int:
    """``nopath report TARGET -o FILE``."""
    from nopath.cli._files import check_output
    from nopath.viz.report_html import write_report

    check_output("--out", args.out)
    say = _Say(args.quiet)
    t, view = _build(args, say)
    png = _cspace_png(t, say)
    say(f"writing {args.out}")
    try:
        p = write_report(args.out, view, cspace_png=png, explained=t["explained"])
    except OSError as exc:
        raise InputError(f"--out: cannot write {args.out} ({exc})") from exc
    size = p.stat().st_size
    print(
        f"{view.problem}: {view.verdict.replace('_', ' ')}"
        + (f" (culprits {', '.join(view.culprits)})" if view.culprits else "")
        + f"\nReport written to {p} ({size / 1e6:.1f} MB); open it in a browser, no network needed."
    )
    return 0


def run_view_command(args) -> int:
    """``nopath view TARGET``: serve until Ctrl-C."""
    from nopath._optional import require
    from nopath.viz.live import LiveView, check_port

    require("viser", "view", "the live 3-D view")
    check_port(args.host, args.port)  # before the work, not after
    say = _Say(args.quiet)
    _, view = _build(args, say)
    say("starting the viewer")
    live = LiveView(view, host=args.host, port=args.port)
    print(
        f"{view.problem}: {view.verdict.replace('_', ' ')}"
        + (f" (culprits {', '.join(view.culprits)})" if view.culprits else "")
        + f"\nThe 3-D view is at {live.url} (Ctrl-C to stop).",
        flush=True,
    )
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        print("\nnopath: view stopped", file=sys.stderr)
        return 0
    finally:
        live.stop()
