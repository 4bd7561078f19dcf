"""``nopath plot``: argument parsing and the command (the drawing is :mod:`nopath.viz`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from nopath.certificate import CertifyConfig, certify
from nopath.errors import InputError
from nopath.scenarios import load_scenario
from nopath.viz.plots import (
    PLOT_KINDS,
    _check_joints,
    plot_cspace_2d,
    plot_cspace_slice,
    plot_workspace,
    require_matplotlib,
)


def add_plot_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``nopath plot SCENARIO``."""
    parser.add_argument("scenario", help="built-in scenario name or scenario file")
    parser.add_argument(
        "--out",
        metavar="FILE",
        help="output file (default <scenario>-<kind>.png in the current folder); with --kind "
        "both the kind is inserted before the extension (fig.png -> fig-workspace.png, "
        "fig-cspace.png)",
    )
    parser.add_argument(
        "--kind", choices=PLOT_KINDS, default="both", help="which picture(s) (default both)"
    )
    parser.add_argument(
        "--joints",
        nargs=2,
        type=int,
        metavar=("I", "J"),
        help="joint indices (x, y) of the C-space slice through start and goal (default: the "
        "joint along which the start-goal motion meets the obstacles most squarely, and the "
        "joint that moves most; 2-DOF scenarios show the whole C-space)",
    )
    parser.add_argument(
        "--resolution",
        type=float,
        help="lattice resolution (default: the scenario's own)",
    )
    parser.add_argument("--seed", type=int, default=0, help="lattice offset / subsampling seed")
    parser.add_argument(
        "--explain",
        action="store_true",
        help="colour the obstacles whose removal alone restores a verified path (orange)",
    )


def _output_paths(args, scenario_name: str) -> dict[str, Path]:
    kinds = ("workspace", "cspace") if args.kind == "both" else (args.kind,)
    if args.out is None:
        return {k: Path(f"{scenario_name}-{k}.png") for k in kinds}
    out = Path(args.out)
    if out.suffix == "":
        out = out.with_suffix(".png")
    if out.parent != Path() and not out.parent.is_dir():
        raise InputError(f"--out: folder {out.parent} does not exist")
    if len(kinds) == 1:
        return {kinds[0]: out}
    return {k: out.with_name(f"{out.stem}-{k}{out.suffix}") for k in kinds}


def run_plot_command(args) -> int:
    """``nopath plot``: certify once (streamed, no witness search) and write the picture(s)."""
    kind = getattr(args, "kind", "both")
    if kind not in PLOT_KINDS:
        raise InputError(f"--kind must be one of {', '.join(PLOT_KINDS)}, got {kind!r}")
    resolution = getattr(args, "resolution", None)
    if resolution is not None and not resolution > 0:
        raise InputError(f"--resolution must be > 0, got {resolution}")
    require_matplotlib()
    sc = load_scenario(args.scenario)
    joints = _check_joints(getattr(args, "joints", None), sc.dof)
    paths = _output_paths(args, sc.name)
    seed = int(getattr(args, "seed", 0) or 0)
    from nopath.cli._first_run import announce_first_run

    announce_first_run(args)
    cert = certify(
        sc, resolution=resolution, seed=seed, config=CertifyConfig(stream=True, witness_time=0)
    )
    if "workspace" in paths:
        removable = ()
        if getattr(args, "explain", False) and cert.verdict == "infeasible":
            from nopath.removal import explain

            exp = explain(sc, certificate=cert, max_size=1, seed=seed)
            removable = [c.removed[0] for c in exp.sufficient]
        plot_workspace(sc, cert, paths["workspace"], removable=removable)
        print(f"workspace picture written to {paths['workspace']}")
    if "cspace" in paths:
        if sc.dof == 2:
            plot_cspace_2d(sc, cert, paths["cspace"])
        else:
            plot_cspace_slice(sc, cert, paths["cspace"], joints=joints)
        print(f"C-space picture written to {paths['cspace']}")
    return 0
