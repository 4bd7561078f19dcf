"""``nopath explain`` (and ``nopath certify --explain``): the removal sets, action first."""

from __future__ import annotations

import argparse
import json
import sys

from nopath.cspace.limits import parse_limit
from nopath.errors import InputError
from nopath.removal import Explanation, explain


def _names(sets, conj: str = "and") -> str:
    """``A, B and C`` (or ``A``); ``conj`` joins the last two."""
    items = list(sets)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + f" {conj} " + items[-1]


def _candidate_words(candidates) -> str:
    """``8 candidates (4 obstacles, 4 joint limits)`` or ``4 obstacles``."""
    limits = sum(1 for c in candidates if parse_limit(c) is not None)
    n = len(candidates)
    if not limits:
        return f"{n} obstacles"
    return f"{n} candidates ({n - limits} obstacles, {limits} joint limits)"


def _limit_words(claim) -> str:
    """``the upper limit of shoulder_pitch (to 1.57)`` for a widened joint-limit claim."""
    joint, side = parse_limit(claim.removed[0])
    to = claim.evidence.get("widened_to", {}).get(claim.removed[0])
    return f"the {side} limit of {joint}" + (f" (to {to:.4g})" if to is not None else "")


def format_explanation(exp: Explanation) -> str:
    """What to change, for a terminal: the action first, then the evidence per claim."""
    lines = []
    if exp.verdict != "infeasible":
        lines.append("Nothing to remove: " + (exp.notes[0].message if exp.notes else exp.verdict))
        return "\n".join(lines)
    singles = [c.removed[0] for c in exp.sufficient if len(c.removed) == 1]
    sets = [c.removed for c in exp.sufficient if len(c.removed) > 1]
    obstacles = [n for n in singles if parse_limit(n) is None]
    limits = [c for c in exp.sufficient if len(c.removed) == 1 and parse_limit(c.removed[0])]
    if obstacles:
        many = "any one of " if len(obstacles) > 1 else ""
        lines.append(
            f"Remove {many}{_names(obstacles, 'or')} and a path exists (verified paths in the "
            "JSON)."
        )
    if limits:
        words = [_limit_words(c) for c in limits]
        lead = "Or widen" if obstacles else "Widen"
        lines.append(f"{lead} {_names(words, 'or')} and a path exists (verified).")
    if sets:
        lines.append(
            "Or remove together: " + "; ".join(" + ".join(s) for s in sets) + " (verified paths)."
        )
    if not singles and not sets:
        lines.append(f"No set of up to {exp.max_size} obstacle(s) was shown to restore a path.")
    lone = [c.removed[0] for c in exp.insufficient if len(c.removed) == 1]
    culprit_lone = [n for n in lone if n in exp.culprits]
    if culprit_lone:
        verb = "is" if len(culprit_lone) == 1 else "are each"
        lines.append(f"{_names(culprit_lone)} alone {verb} not enough.")
    lines += ["", f"Evidence (resolution {exp.resolution:g})"]
    for c in exp.claims:
        lines.append("  " + _claim_line(c))
    undecided = [c for c in exp.undecided]
    lines.append(
        f"  searched        {len(exp.claims)} set(s) of up to {exp.max_size} of "
        f"{_candidate_words(exp.candidates)} in {exp.timings['search']:.2f} s"
        + ("" if exp.complete else f" (incomplete: {len(undecided)} undecided or budget)")
    )
    for n in exp.notes:
        lines.append(f"  note            {n.message}")
    lines += [
        "",
        "A sufficient set comes with a path verified by nopath's dense re-check: removing it "
        "restores feasibility for the collision model. 'not enough' means still separated at "
        f"resolution {exp.resolution:g} (resolution-dependent, like an infeasible verdict). The "
        "culprits of the certificate are every obstacle on the separating boundary; they are "
        "not a removal set.",
    ]
    return "\n".join(lines)


def _claim_line(c) -> str:
    names = " + ".join(c.removed)
    e = c.evidence
    if c.status == "sufficient":
        return (
            f"{names:<30s} sufficient: {e['planner']} path of {e['waypoints']} waypoints, "
            f"clearance >= {e['min_clearance_bound']:.3g} m ({c.seconds:.2f} s)"
        )
    if c.status == "not_sufficient":
        rest = ", ".join(e.get("culprits", [])) or "-"
        return f"{names:<30s} not enough: still separated by {rest} ({c.seconds:.2f} s)"
    return f"{names:<30s} undecided: {e.get('reason')} ({c.seconds:.2f} s)"


def add_explain_arguments(parser: argparse.ArgumentParser) -> None:
    from nopath.cli._scene import add_clearance_argument

    parser.add_argument("scenario", metavar="SCENARIO")
    add_clearance_argument(parser)
    parser.add_argument(
        "--max-size", type=int, default=2, help="largest removal set searched (default 2)"
    )
    parser.add_argument(
        "--time", type=float, default=60.0, help="seconds for the search (default 60)"
    )
    parser.add_argument("--resolution", type=float, default=None, help="lattice resolution")
    parser.add_argument("--seed", type=int, default=0, help="random seed; default 0")
    parser.add_argument("--json", action="store_true", help="print the explanation as JSON")
    add_how_much_arguments(parser)


def add_how_much_arguments(
    parser: argparse.ArgumentParser,
    *,
    after: str = "",
    time: float = 120.0,
    tolerance: bool = True,
) -> None:
    """``--how-much`` and ``--how-much-time`` (and ``--tolerance``), for every command that
    sizes removal sets; ``after`` names the flag it needs (``--explain``)."""
    parser.add_argument(
        "--how-much",
        action="store_true",
        help=(f"with {after}: " if after else "")
        + "for each obstacle or limit that alone opens a path, the smallest move away from "
        "its removal's path or along its axes, uniform shrink, or widening that does, as a "
        "bracket with evidence on both sides",
    )
    parser.add_argument(
        "--how-much-time",
        type=float,
        default=time,
        help=f"seconds per member for --how-much (default {time:g})",
    )
    if tolerance:
        parser.add_argument(
            "--tolerance",
            type=float,
            default=0.01,
            help="bracket width of a move, m (default 0.01; limits: 0.02 rad)",
        )


def run_explain_command(args) -> int:
    """Handler of ``nopath explain``."""
    from nopath.cli._first_run import announce_first_run
    from nopath.cli._scene import apply_scene
    from nopath.removal.adjust import AdjustConfig, adjust_sufficient
    from nopath.scenarios import load_scenario

    if args.how_much and not (args.tolerance > 0 and args.how_much_time > 0):
        raise InputError("--tolerance and --how-much-time must be > 0")
    sc = apply_scene(load_scenario(args.scenario), args)
    announce_first_run(args)

    def say(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    exp = explain(
        sc,
        progress=None if args.json else say,
        max_size=args.max_size,
        time=args.time,
        seed=args.seed,
        resolution=args.resolution,
    )
    adjustments = []
    if args.how_much:
        adjustments = adjust_sufficient(
            sc,
            exp,
            time=args.how_much_time,
            seed=args.seed,
            resolution=args.resolution,
            config=AdjustConfig(tolerance_m=args.tolerance),
            progress=None if args.json else say,
        )
    if args.json:
        d = exp.to_dict()
        if args.how_much:
            d["how_much"] = [a.to_dict() for a in adjustments]
        print(json.dumps(d, indent=2))
    else:
        print(f"{exp.problem}: {exp.verdict.upper()}; culprits: {', '.join(exp.culprits) or '-'}")
        print(format_explanation(exp))
        if args.how_much:
            print("\n" + format_how_much(adjustments))
    return 0


def format_how_much(adjustments) -> str:
    """The "how much" table: per member its best change (and its shrink), the change still
    certified infeasible, the change with a verified path, and the status."""
    lines = ["How much (each alone; infeasible at the lower end, a verified path at the upper)"]
    if not adjustments:
        return lines[0] + "\n  nothing: no single obstacle or limit opens a path"
    rows = [("member", "change", "infeasible at", "path at", "status")]
    for a in adjustments:
        shown = [a.best] if a.best is not None else []
        if a.shrink is not None and a.shrink is not a.best and a.shrink.b is not None:
            shown.append(a.shrink)
        if not shown:
            rows.append((a.member, "-", "-", "-", "no verified path found"))
        for b in shown:
            lo, hi, unit = b.scaled()
            what = {"move": f"move {b.way}", "shrink": "shrink"}.get(
                b.change, f"widen {b.direction} limit"
            )
            rows.append((a.member, what, f"{lo:.3g} {unit}", f"{hi:.3g} {unit}", b.status))
    widths = [max(len(r[i]) for r in rows) for i in range(5)]
    for r in rows:
        lines.append("  " + "  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
    return "\n".join(lines)
