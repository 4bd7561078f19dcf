"""How much to change (nopath.adjust): brackets checked against closed-form truth.

Two planar arms (a link of 0.5 m, radius 0.03, swinging about z; a small sphere on a second
joint at its end) that must swing through angle 0, where a ball blocks them. The smallest change
that opens a path is computed here from the geometry alone:

* moving the ball along +x (or +z) until it is out of reach of everything the arm sweeps;
* widening the second joint's limit until the offset tip can pass the ball.

Below that change no path exists for any joint motion (every path passes angle 0), above it
the ball is out of reach (or the tip can go round), so a verified path at ``b`` and an
infeasible certificate at ``a`` must bracket the exact value: ``a <= s* <= b``.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from nopath.errors import InputError
from nopath.removal import AdjustConfig, adjust

ARM = """<robot name="{name}">
  <link name="base"/>
  <link name="arm"><collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><cylinder radius="0.03" length="0.5"/></geometry></collision></link>
  <link name="tip"><collision><origin xyz="{tip} 0 0"/><geometry><sphere radius="0.02"/>
    </geometry></collision></link>
  <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-2.0" upper="2.0"/></joint>
  <joint name="spin" type="revolute"><parent link="arm"/><child link="tip"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="{lo}" upper="{hi}"/></joint>
</robot>
"""

CFG = AdjustConfig(tolerance_m=0.02, tolerance_rad=0.04, witness_time=0.5)
needs_ompl = pytest.mark.skipif(
    __import__("importlib").util.find_spec("ompl") is None, reason="needs OMPL (nopath[plan])"
)


def _scenario(tmp: Path, name: str, tip: float, lo: float, hi: float, ball, radius) -> Path:
    (tmp / f"{name}.urdf").write_text(ARM.format(name=name, tip=tip, lo=lo, hi=hi))
    sc = tmp / f"{name}.yaml"
    sc.write_text(
        f"name: {name}\nrobot: {{urdf: {name}.urdf}}\nscene:\n  obstacles:\n"
        f"    - {{name: ball, type: sphere, center: {list(ball)}, radius: {radius}}}\n"
        "start: [-1.5, 0.0]\ngoal: [1.5, 0.0]\nresolution: 0.05\n"
    )
    return sc


@needs_ompl
def test_moving_a_ball_out_of_reach(tmp_path):
    # Tip sphere (radius 0.02) centred on the second joint at x = 0.5: it reaches x = 0.52.
    # Ball (radius 0.1) at x = 0.55. Along +x it clears the tip when 0.55 + s - 0.5 > 0.12,
    # s* = 0.07 (the link's flat end needs only 0.05). Along +z: the tip needs
    # sqrt(0.05^2 + s^2) > 0.12 and the link's end disc sqrt(0.05^2 + (s - 0.03)^2) > 0.1,
    # s* = 0.03 + sqrt(0.0075) = 0.1166.
    sc = _scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1)
    res = adjust(sc, "ball", directions=["+z", "+x"], time=120, config=CFG)
    truth = {"+x": 0.07, "+z": 0.03 + math.sqrt(0.0075)}
    for b in res.brackets:
        assert b.b is not None, b
        assert b.a <= truth[b.direction] <= b.b, (b.direction, b.a, b.b)
        assert "ball" in b.evidence["culprits_at_a"] and b.evidence["clearance_at_b"] > 0
    # the best is narrowed to the tolerance; +z, which cannot beat it, is certified once, one
    # tolerance below the best's upper end, and left there
    z, x = res.brackets
    assert x.b - x.a <= 2 * CFG.tolerance_m + 1e-9
    if x.status == "bracket":
        assert x.b - x.a <= CFG.tolerance_m + 1e-9
    assert z.a >= x.b - CFG.tolerance_m - 1e-9, (z, x)
    assert res.best.direction == "+x"
    assert "move >=" in res.best.words() and "along +x" in res.best.words()
    # the other order gives the same best, and +z again stops once it cannot beat it
    lines: list[str] = []
    res = adjust(sc, "ball", directions=["+x", "+z"], time=120, config=CFG, progress=lines.append)
    x2, z2 = res.brackets
    assert res.best.direction == "+x" and x2.a <= truth["+x"] <= x2.b
    assert x2.b - x2.a <= 2 * CFG.tolerance_m + 1e-9
    assert z2.b is None or z2.a >= x2.b - CFG.tolerance_m - 1e-9, (z2, x2)
    # one progress line per step, naming the change and its answer (the first step is 8
    # tolerances, 0.16 m, beyond s* = 0.07); the path found there is re-checked at smaller
    # moves, and b comes down without a certification
    assert len(lines) >= x2.evidence["certifications"] + z2.evidence["certifications"]
    assert all(ln.startswith("how much: ball move ") for ln in lines), lines
    assert lines[0] == "how much: ball move +x by 0.16 m: a verified path", lines
    assert "still holds (re-checked)" in lines[1], lines
    assert x2.evidence["rechecks"] > 0


@needs_ompl
def test_widening_a_limit_until_the_tip_passes(tmp_path):
    # Tip sphere 0.08 off the second joint; ball (radius 0.04) at x = 0.6. With the second
    # angle phi the tip centre lies at distance |p| = sqrt(0.2564 + 0.08 cos phi) from the
    # base; it can touch the ball for some swing angle iff |p| > 0.6 - 0.06, i.e.
    # cos phi > 0.44. So the path round the ball needs phi > acos(0.44): the upper limit 0.5
    # must widen by acos(0.44) - 0.5 = 0.6152 rad.
    sc = _scenario(tmp_path, "offset", 0.08, -0.5, 0.5, (0.6, 0.0, 0.0), 0.04)
    res = adjust(sc, "limit:spin:upper", time=120, config=CFG)
    (b,) = res.brackets
    truth = math.acos(0.44) - 0.5
    assert b.change == "widen" and b.unit == "rad" and b.b is not None
    assert b.a <= truth <= b.b, (b.a, b.b, truth)
    assert b.b - b.a <= 2 * CFG.tolerance_rad + 1e-9
    assert "limit:spin:upper" in b.evidence["culprits_at_a"]


def test_bad_input(tmp_path):
    sc = _scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1)
    with pytest.raises(InputError, match="unknown obstacle 'wall'"):
        adjust(sc, "wall")
    with pytest.raises(InputError, match="unknown direction"):
        adjust(sc, "ball", directions=["+w"])
    with pytest.raises(InputError, match="no joint 'elbow'"):
        adjust(sc, "limit:elbow:upper")
    with pytest.raises(InputError, match="tolerance_m must be"):
        AdjustConfig(tolerance_m=-0.01)
    with pytest.raises(InputError, match="time must be"):
        adjust(sc, "ball", time=0)


@needs_ompl
def test_shrinking_a_ball_until_the_tip_passes(tmp_path):
    # The tip sphere (radius 0.02 on the second joint at x = 0.5) sweeps out to 0.52 from the
    # base; the arm's cylinder reaches sqrt(0.5^2 + 0.03^2) = 0.5009. The ball (radius 0.1 at
    # x = 0.55) lets the swing pass iff its radius is below 0.55 - 0.52 = 0.03: a shrink of
    # s* = 1 - 0.03 / 0.1 = 0.7.
    sc = _scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1)
    cfg = AdjustConfig(tolerance_shrink=0.04, witness_time=0.5)
    res = adjust(sc, "ball", directions=["shrink"], time=180, config=cfg)
    (b,) = res.brackets
    assert b.change == "shrink" and b.unit == "fraction" and b.b is not None, b
    assert b.a <= 0.7 <= b.b, (b.a, b.b)
    assert b.b - b.a <= 2 * cfg.tolerance_shrink + 1e-9
    assert "shrink >=" in b.words() and "%" in b.words()


def test_a_halfspace_does_not_shrink(tmp_path):
    sc = _scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1)
    text = sc.read_text().replace(
        "radius: 0.1}",
        "radius: 0.1}\n    - {name: floor, type: halfspace, normal: [0, 0, 1], offset: -1.0}",
    )
    sc.write_text(text)
    with pytest.raises(InputError, match="only spheres, capsules, boxes and cylinders shrink"):
        adjust(sc, "floor", directions=["shrink"], time=5)


@needs_ompl
def test_batch_explains_and_sizes_each_infeasible_query(tmp_path, capsys):
    # The ball scene of the first test through `nopath batch --explain --how-much`: the line
    # of the infeasible query names the ball as sufficient alone, and its best move brackets
    # the closed-form s* = 0.07 away from the arm (+x) (along +-y it takes 0.286, along +-z
    # 0.1166, along -x more than 0.5); a feasible query (the arm swinging short of the ball)
    # carries no explanation.
    import json

    from nopath.cli.main import main

    sc = _scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1)
    qf, out = tmp_path / "q.jsonl", tmp_path / "r.jsonl"
    qf.write_text(
        '{"id": "blocked", "start": [-1.5, 0.0], "goal": [1.5, 0.0]}\n'
        '{"id": "free", "start": [-1.5, 0.0], "goal": [-0.5, 0.0]}\n'
    )
    argv = ["batch", str(sc), str(qf), "-o", str(out), "--quiet", "--witness", "always"]
    assert main([*argv, "--how-much"]) == 2
    assert "add --explain" in capsys.readouterr().err
    how = ["--explain", "--how-much", "--how-much-time", "30", "--tolerance", "0.02"]
    assert main([*argv, *how]) == 0
    rows = {r["id"]: r for r in map(json.loads, out.read_text().splitlines())}
    assert rows["blocked"]["verdict"] == "infeasible" and rows["free"]["verdict"] == "feasible"
    assert "explanation" not in rows["free"]
    exp = rows["blocked"]["explanation"]
    assert [c["removed"] for c in exp["sufficient"]] == [["ball"]]
    (ball,) = exp["how_much"]
    best = ball["best"]
    # "away" from the removal's path (here +x) is searched first
    assert best["direction"] == "away" and best["a"] <= 0.07 <= best["b"], best
    assert abs(best["evidence"]["direction_vector"][0] - 1.0) < 1e-3, best
    # the 30 s cut the others short, and what they found is no better
    for b in ball["brackets"]:
        assert b["b"] is None or b["b"] >= best["b"], b


def test_the_how_much_table_and_its_flags(capsys):
    from nopath.cli.explain import format_how_much
    from nopath.cli.main import main
    from nopath.removal.adjust import Adjustment, Bracket

    moved = Bracket("box", "move", "+y", "bracket", 0.21, 0.22, "m")
    shrunk = Bracket("box", "shrink", "shrink", "bracket", 0.5, 0.52, "fraction")
    lim = Bracket("limit:j:upper", "widen", "upper", "undecided", 0.6, 0.7, "rad")
    none = Bracket("post", "move", "+x", "none", 0.0, None, "m")
    text = format_how_much(
        [
            Adjustment("box", [moved, shrunk], 1.0),
            Adjustment("limit:j:upper", [lim], 1.0),
            Adjustment("post", [none], 1.0),
        ]
    )
    rows = [r.split() for r in text.splitlines()[2:]]
    assert rows == [
        ["box", "move", "along", "+y", "21", "cm", "22", "cm", "bracket"],
        ["box", "shrink", "50", "%", "52", "%", "bracket"],
        ["limit:j:upper", "widen", "upper", "limit", "0.6", "rad", "0.7", "rad", "undecided"],
        ["post", "-", "-", "-", "no", "verified", "path", "found"],
    ]
    assert "nothing" in format_how_much([])
    assert main(["certify", "planar-2dof", "--how-much"]) == 2
    assert "add --explain" in capsys.readouterr().err


@needs_ompl
def test_away_from_the_removal_path_is_the_way_out(tmp_path):
    # The ball scene: with the ball removed, the arm swings through angle 0, where its tip
    # (centre (0.5, 0, 0)) passes nearest the ball's centre (0.55, 0, 0). Away from it is +x,
    # whose closed-form s* is 0.07 (first test).
    import numpy as np

    from nopath.removal import explain
    from nopath.removal.adjust import away_direction
    from nopath.scenarios import load_scenario

    sc = load_scenario(_scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1))
    exp = explain(sc, max_size=1, time=60)
    (claim,) = exp.sufficient
    assert claim.removed == ("ball",)
    u = away_direction(sc, "ball", claim.path)
    assert np.allclose(u, [1.0, 0.0, 0.0], atol=1e-3), u
    res = adjust(sc, "ball", directions=["away"], path=claim.path, time=60, config=CFG)
    (b,) = res.brackets
    assert b.direction == "away" and b.a <= 0.07 <= b.b + 1e-3, b
    assert "away from its removal's path" in b.words()
    with pytest.raises(InputError, match="needs the path"):
        adjust(sc, "ball", directions=["away"])


@needs_ompl
def test_a_budget_that_runs_out_is_undecided_not_none(tmp_path):
    # 0.02 s cannot reach the ball's s* = 0.07 along +x from 0.02 (each step certifies, and
    # one certification takes longer): the answer must say the budget ended, never "no path up
    # to the cap". (0.3 s was reachable once the witness planner got faster.)
    import dataclasses

    sc = _scenario(tmp_path, "swing", 0.0, -1.0, 1.0, (0.55, 0.0, 0.0), 0.1)
    cfg = dataclasses.replace(CFG, first_step=1.0)
    res = adjust(sc, "ball", directions=["+x"], time=0.02, config=cfg)
    (b,) = res.brackets
    assert b.b is None and b.status == "undecided", b
    assert "budget" in b.evidence["reason"], b.evidence
