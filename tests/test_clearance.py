"""``--clearance`` (padding): every verdict respects the margin, checked against closed-form truth.

A link of 0.5 m (radius 0.03) swings about z from -1.5 to 1.5 rad; a sphere of radius 0.02 sits
on its end (x = 0.5), a ball of radius 0.1 at x = 0.65 on the swing's path. Every motion passes
swing angle 0, where the tip sphere comes closest: centre distance 0.15, gap 0.15 - 0.12 = 0.03
(the link's flat end has 0.15 - 0.1 = 0.05). So a path with clearance c exists iff c < 0.03.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from nopath import certify, load_scenario
from nopath.certificate import CertifyConfig
from nopath.cli.main import main
from nopath.errors import InputError

ARM = """<robot name="swing">
  <link name="base"/>
  <link name="arm"><collision><origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><cylinder radius="0.03" length="0.5"/></geometry></collision></link>
  <link name="tip"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="swing" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-2.0" upper="2.0"/></joint>
  <joint name="spin" type="revolute"><parent link="arm"/><child link="tip"/>
    <origin xyz="0.5 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint>
</robot>
"""
GAP = 0.03  # the exact clearance of the best path (module docstring)
needs_ompl = pytest.mark.skipif(
    __import__("importlib").util.find_spec("ompl") is None, reason="needs OMPL (nopath[plan])"
)


def _scenario(tmp: Path, extra: str = "") -> Path:
    (tmp / "swing.urdf").write_text(ARM)
    sc = tmp / "swing.yaml"
    sc.write_text(
        "name: swing\nrobot: {urdf: swing.urdf}\nscene:\n  obstacles:\n"
        "    - {name: ball, type: sphere, center: [0.65, 0, 0], radius: 0.1}\n"
        f"start: [-1.5, 0.0]\ngoal: [1.5, 0.0]\nresolution: 0.05\n{extra}"
    )
    return sc


def test_padding_shifts_every_value_by_the_margin(tmp_path):
    sc = load_scenario(_scenario(tmp_path))
    import numpy as np

    Q = np.array([[0.0, 0.0], [0.3, 0.5], [-1.0, 0.2]])
    plain = sc.sdf(Q)[0]
    padded = sc.with_clearance(0.01).sdf(Q)[0]
    assert np.allclose(padded, plain - 0.01)
    # at swing 0 the tip is the closest solid: the exact gap
    assert plain[0] == pytest.approx(GAP, abs=1e-9)


@needs_ompl
def test_below_the_gap_a_path_keeps_the_margin(tmp_path):
    sc = load_scenario(_scenario(tmp_path)).with_clearance(GAP - 0.01)
    cert = certify(sc, config=CertifyConfig(witness_time=2.0))
    assert cert.verdict == "feasible"
    assert cert.model["clearance"] == pytest.approx(GAP - 0.01)
    # the verified bound is past the padding: the real clearance is at least bound + padding
    assert cert.witness["min_clearance_bound"] > 0
    assert cert.witness["min_clearance_bound"] + (GAP - 0.01) <= GAP + 1e-9


def test_above_the_gap_no_path_keeps_the_margin(tmp_path):
    sc = load_scenario(_scenario(tmp_path, "clearance: 0.04\n"))
    assert sc.clearance == 0.04
    cert = certify(sc, config=CertifyConfig(witness_time=0.5))
    assert cert.verdict == "infeasible"
    # the band across the spin joint is closed by its two limit faces
    assert [c for c in cert.culprits if not c.startswith("limit:")] == ["ball"]
    # without the margin the straight swing is free
    plain = certify(sc.with_clearance(0.0), config=CertifyConfig(witness_time=0.5))
    assert plain.verdict in ("feasible", "not_separated")


def test_a_proof_is_refused_under_a_margin(tmp_path):
    sc = load_scenario(_scenario(tmp_path, "clearance: 0.04\n"))
    cert = certify(sc, config=CertifyConfig(witness_time=0, prove=True, proof_time=5))
    assert cert.verdict == "infeasible"
    assert not cert.proof.proven and cert.proof.failed.startswith("clearance")


def test_an_endpoint_inside_the_margin_is_named(tmp_path):
    # the start at swing 0 is 0.03 from the ball: inside a 0.05 margin
    path = _scenario(tmp_path, "clearance: 0.05\n")
    path.write_text(path.read_text().replace("start: [-1.5, 0.0]", "start: [0.0, 0.0]"))
    with pytest.raises(InputError, match=r"start is in collision .*clearance of 0.05 m.*ball"):
        load_scenario(path).problem()


@pytest.mark.parametrize("bad", ["-0.1", "nan", "true", "'1 cm'"])
def test_a_bad_margin_names_the_field(tmp_path, bad):
    with pytest.raises(InputError, match="clearance"):
        load_scenario(_scenario(tmp_path, f"clearance: {bad}\n"))


def test_cli_clearance_and_exit_codes(tmp_path, capsys):
    sc = _scenario(tmp_path)
    rc = main(["certify", str(sc), "--clearance", "0.04", "--quiet", "--witness-time", "0.5"])
    out = capsys.readouterr().out
    assert rc == 0 and out.startswith("swing: INFEASIBLE")
    rc = main(["certify", str(sc), "--clearance", "-1", "--quiet"])
    assert rc == 2 and "clearance" in capsys.readouterr().err


@needs_ompl
def test_cli_path_file(tmp_path, capsys):
    sc = _scenario(tmp_path)
    csv_path, json_path = tmp_path / "p.csv", tmp_path / "p.json"
    rc = main(["certify", str(sc), "--quiet", "--path", str(csv_path)])
    out = capsys.readouterr().out
    assert rc == 3 and out.startswith("swing: FEASIBLE: a collision-free path exists (clearance")
    rows = csv_path.read_text().splitlines()
    assert rows[0] == "swing,spin" and len(rows) >= 3
    first = [float(v) for v in rows[1].split(",")]
    assert first == pytest.approx([-1.5, 0.0])
    rc = main(["certify", str(sc), "--json", "--path", str(json_path)])
    doc = json.loads(json_path.read_text())
    assert rc == 3 and doc["joints"] == ["swing", "spin"]
    assert doc["waypoints"][-1] == pytest.approx([1.5, 0.0])
    # an infeasible answer writes no path, and says so
    rc = main(["certify", str(sc), "--quiet", "--clearance", "0.04", "--path", str(csv_path)])
    assert rc == 0 and "No path written" in capsys.readouterr().out
