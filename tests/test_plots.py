"""Pictures: `nopath plot` writes valid PNGs, culprits are red, bad input fails clearly."""

from __future__ import annotations

import argparse
import builtins

import numpy as np
import pytest

import nopath
from nopath import InputError
from nopath.cli.plot import add_plot_arguments, run_plot_command
from nopath.viz.plots import (
    CULPRIT_COLOR,
    OBSTACLE_COLOR,
    default_projection_joints,
    plot_workspace,
    require_matplotlib,
)

pytest.importorskip("matplotlib")

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FOUR_DOF = "4dof-link2"
needs_4dof = pytest.mark.skipif(
    FOUR_DOF not in nopath.builtin_names(), reason=f"built-in {FOUR_DOF} not present"
)


def _parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="nopath plot")
    add_plot_arguments(parser)
    return parser.parse_args(list(argv))


def _assert_png(path) -> None:
    assert path.is_file(), f"{path} was not written"
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, f"{path} is not a PNG (starts {data[:8]!r})"
    assert len(data) > 10_000, f"{path} is suspiciously small ({len(data)} bytes)"


@pytest.fixture(scope="module")
def planar_cert():
    sc = nopath.load_scenario("planar-2dof")
    cert = nopath.certify(sc, config=nopath.CertifyConfig(stream=True, witness_time=0))
    return sc, cert


def test_plot_command_planar_writes_both_pngs(tmp_path, capsys):
    args = _parse("planar-2dof", "--out", str(tmp_path / "fig.png"))
    assert run_plot_command(args) == 0
    for kind in ("workspace", "cspace"):
        _assert_png(tmp_path / f"fig-{kind}.png")
    out = capsys.readouterr().out
    assert "fig-workspace.png" in out and "fig-cspace.png" in out, out


def test_plot_command_default_names_in_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run_plot_command(_parse("planar-2dof", "--kind", "workspace")) == 0
    _assert_png(tmp_path / "planar-2dof-workspace.png")
    assert not (tmp_path / "planar-2dof-cspace.png").exists(), "--kind workspace wrote a C-space"


@needs_4dof
def test_plot_command_4dof_writes_both_pngs(tmp_path):
    args = _parse(FOUR_DOF, "--out", str(tmp_path / "arm"), "--resolution", "0.15")
    assert run_plot_command(args) == 0
    for kind in ("workspace", "cspace"):
        _assert_png(tmp_path / f"arm-{kind}.png")


@needs_4dof
def test_plot_command_4dof_explicit_joints(tmp_path):
    out = tmp_path / "proj.png"
    args = _parse(FOUR_DOF, "--kind", "cspace", "--joints", "0", "3", "--out", str(out))
    args.resolution = 0.15
    assert run_plot_command(args) == 0
    _assert_png(out)


def test_workspace_culprits_red_others_grey(tmp_path, planar_cert):
    sc, cert = planar_cert
    assert cert.culprits, "planar-2dof is expected to have culprits"
    res = plot_workspace(sc, cert, tmp_path / "ws.png")
    _assert_png(res.path)
    assert res.view == "top", "a 2-DOF arm is drawn as a top view"
    assert set(res.obstacle_colors) == set(sc.scene.names)
    for name, color in res.obstacle_colors.items():
        want = CULPRIT_COLOR if name in cert.culprits else OBSTACLE_COLOR
        assert color == want, f"{name}: drawn {color}, expected {want}"


def test_workspace_from_culprit_names_3d(tmp_path):
    name = FOUR_DOF if FOUR_DOF in nopath.builtin_names() else "planar-2dof"
    sc = nopath.load_scenario(name)
    red = sc.scene.names[0]
    res = plot_workspace(sc, [red], tmp_path / "ws.png")
    _assert_png(res.path)
    assert res.obstacle_colors[red] == CULPRIT_COLOR
    assert all(c == OBSTACLE_COLOR for n, c in res.obstacle_colors.items() if n != red)
    if sc.dof > 2:
        assert res.view == "3d"


def test_workspace_unknown_culprit_is_input_error(tmp_path, planar_cert):
    sc, _ = planar_cert
    with pytest.raises(InputError, match="unknown culprit"):
        plot_workspace(sc, ["no_such_obstacle"], tmp_path / "ws.png")


@pytest.mark.parametrize("joints", [("0", "5"), ("1", "1"), ("-1", "0")])
def test_bad_joints_are_input_errors(tmp_path, joints):
    args = _parse("planar-2dof", "--joints", *joints, "--out", str(tmp_path / "x.png"))
    with pytest.raises(InputError, match="joints"):
        run_plot_command(args)
    assert not list(tmp_path.iterdir()), "nothing is written when the arguments are wrong"


def test_bad_resolution_and_out_folder(tmp_path):
    with pytest.raises(InputError, match="resolution"):
        run_plot_command(_parse("planar-2dof", "--resolution", "0"))
    with pytest.raises(InputError, match="does not exist"):
        run_plot_command(_parse("planar-2dof", "--out", str(tmp_path / "nope" / "x.png")))


def test_default_projection_joints_prefers_spread_then_motion():
    class _Trace:
        points = np.array([[0.0, -1.0, 0.1, 0.0], [0.0, 1.0, 0.2, 2.0], [0.1, 0.0, 0.1, 1.0]])
        edge_component = np.zeros(3, dtype=np.int64)

    class _Comp:
        id, separating = 0, True

    class _Cert:
        trace, components = _Trace(), [_Comp()]

    assert default_projection_joints(_Cert(), 4) == (1, 3)
    # joints 1 and 3 spread equally relative to their ranges; joint 3 moves, joint 1 does not
    lo, hi = np.array([-1.0, -1.0, -1.0, 0.0]), np.array([1.0, 1.0, 1.0, 2.0])
    start, goal = np.zeros(4), np.array([0.0, 0.0, 0.5, 1.0])
    assert default_projection_joints(_Cert(), 4, start, goal, lo, hi) == (1, 3)
    goal = np.array([0.0, 0.5, 0.0, 0.0])
    _Trace.points = np.array([[0.0, -1.0, -1.0, 0.0], [0.0, 1.0, 1.0, 2.0]])
    _Trace.edge_component = np.zeros(2, dtype=np.int64)
    assert default_projection_joints(_Cert(), 4, start, goal, lo, hi)[0] == 1, (
        "among equal spreads the joint the segment moves comes first"
    )


def test_missing_matplotlib_names_the_extra(monkeypatch, tmp_path):
    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError(f"No module named {name!r}")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    with pytest.raises(InputError, match=r"pip install 'nopath\[plot\]'"):
        require_matplotlib()
    with pytest.raises(InputError, match=r"nopath\[plot\]"):
        run_plot_command(_parse("planar-2dof", "--out", str(tmp_path / "x.png")))


LIFT_SPIN_SWING = """<robot name="lss">
  <link name="base"/><link name="riser"/>
  <link name="spinner"/>
  <link name="arm"><collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><cylinder radius="0.03" length="0.5"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="0.5 0 0"/><geometry><sphere radius="0.02"/>
    </geometry></collision></link>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="riser"/>
    <axis xyz="0 0 1"/><limit lower="-0.05" upper="0.05"/></joint>
  <joint name="spin" type="revolute"><parent link="riser"/><child link="spinner"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1"/></joint>
  <joint name="swing" type="revolute"><parent link="spinner"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2"/></joint>
  <joint name="fixed_tip" type="fixed"><parent link="arm"/><child link="tip"/></joint>
</robot>
"""


def _lift_spin_swing(tmp_path):
    # Only the third joint (swing) moves from start to goal, through a ball on its path: the
    # ball blocks it, and the boundary's normal at the crossing lies along swing (the ball's
    # centre is at the arm's height, and spinning the arm about its own axis moves nothing).
    (tmp_path / "lss.urdf").write_text(LIFT_SPIN_SWING)
    sc = tmp_path / "lss.yaml"
    sc.write_text(
        "name: lss\nrobot: {urdf: lss.urdf}\nscene:\n  obstacles:\n"
        "    - {name: ball, type: sphere, center: [0.6, 0, 0], radius: 0.1}\n"
        "start: [0, 0, -1.5]\ngoal: [0, 0, 1.5]\nresolution: 0.1\n"
    )
    return nopath.load_scenario(sc)


def test_slice_picks_the_joint_that_blocks(tmp_path):
    from nopath.viz.plots import _slice_configurations, slice_joints

    sc = _lift_spin_swing(tmp_path)
    # the old rule (the joints the boundary spreads most along, then the ones that move) sees
    # start and goal as one point whenever it leaves out swing; the slice must show swing
    jx, jy = slice_joints(sc)
    assert jx == 2 and jy != 2
    # the slice contains start, goal and the straight motion between them
    s, g = sc.start, sc.goal
    for t in (0.0, 0.3, 1.0):
        q = s + t * (g - s)
        got = _slice_configurations(s, g, jx, jy, np.array([q[jx]]), np.array([q[jy]]))[0]
        assert np.allclose(got, q)


def test_slice_picture_of_a_3dof_scene(tmp_path):
    from nopath.viz.plots import plot_cspace_slice

    sc = _lift_spin_swing(tmp_path)
    cert = nopath.certify(sc, config=nopath.CertifyConfig(witness_time=0))
    out = plot_cspace_slice(sc, cert, tmp_path / "slice.png")
    _assert_png(out)
    with pytest.raises(InputError, match="joints"):
        plot_cspace_slice(sc, cert, tmp_path / "bad.png", joints=(1, 1))
