"""A new user's first hour (issue 26): the first run speaks at once, the report's words, what
``python -m nopath``, ``nopath scenarios``, YAML errors and a printed Problem look like, and the
GJK-free kernel that makes a first run of a primitive scene compile faster."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import nopath
from nopath._compile import CompileClock, cold
from nopath.cli.main import main
from nopath.cli.report import format_certificate, length_words
from nopath.errors import InputError
from nopath.geometry import BOX, CAPSULE, CONVEX, CYLINDER, HALFSPACE, SPHERE
from nopath.geometry.pairs import decided_by_gjk, needs_gjk, pair_value, pair_value_gjk


# ------------------------------------------------------------------ first run
class _FakeDispatcher:
    def __init__(self, index: str) -> None:
        self._cache = type("C", (), {"_cache_file": type("F", (), {"_index_path": index})()})()


def test_cold_is_true_until_a_cache_index_exists(tmp_path):
    index = tmp_path / "k.nbi"
    assert cold([_FakeDispatcher(str(index))])
    index.write_bytes(b"")
    assert not cold([_FakeDispatcher(str(index))])


def test_compile_clock_counts_a_compile_and_nothing_after():
    from numba import njit

    @njit
    def twice(x):
        return 2.0 * x

    with CompileClock() as first:
        twice(1.0)
    with CompileClock() as again:
        twice(2.0)
    assert first.seconds > 0 and again.seconds == 0


def test_the_first_run_line_comes_first(monkeypatch, capsys):
    import nopath._compile

    monkeypatch.setattr(nopath._compile, "cold", lambda ds: True)  # read at each call
    rc = main(["certify", "planar-2dof", "--witness-time", "0"])
    err = capsys.readouterr().err
    assert rc == 0 and err.startswith("nopath: first run: compiling nopath's kernels")
    main(["certify", "planar-2dof", "--witness-time", "0", "--quiet"])
    assert "first run" not in capsys.readouterr().err


def test_certify_counts_model_and_compile_time():
    cert = nopath.certify("planar-2dof", config=nopath.CertifyConfig(witness_time=0))
    t = cert.timings
    assert t["model"] > 0 and t["compile"] >= 0
    assert t["total"] >= t["model"] + t["trace"]


# ------------------------------------------------------------------ the kernel without GJK
_KINDS = [SPHERE, CAPSULE, BOX, CYLINDER, HALFSPACE]


def _params(kind):
    return {
        SPHERE: np.array([0.2, 0, 0, 0.0]),
        CAPSULE: np.array([0.1, 0.3, 0, 0.0]),
        BOX: np.array([0.2, 0.3, 0.1, 0.0]),
        CYLINDER: np.array([0.1, 0.3, 0, 0.0]),
        HALFSPACE: np.array([0.0, 0, 0, 0.0]),
    }[kind]


def _rot(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w, x, y, z = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_without_gjk_every_closed_form_pair_is_unchanged_and_a_gjk_pair_is_nan():
    rng = np.random.default_rng(0)
    V = np.empty((0, 3))
    checked = nan = 0
    for ka in _KINDS:
        for kb in _KINDS:
            if ka == HALFSPACE and kb == HALFSPACE:
                continue
            for _ in range(20):
                Ra, Rb = _rot(rng), _rot(rng)
                ta, tb = rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3
                args = (ka, _params(ka), Ra, ta, V, kb, _params(kb), Rb, tb, V, np.inf, False)
                full = pair_value(*args)
                lean = pair_value_gjk(*args, None)
                if decided_by_gjk(ka, kb):
                    assert np.isnan(lean)
                    nan += 1
                else:
                    assert lean == full, (ka, kb)
                    checked += 1
    assert checked > 100 and nan > 0


def test_the_model_chooses_the_kernel_by_its_pairs(tmp_path):
    assert nopath.load_scenario("planar-2dof").sdf._gjk is None
    assert needs_gjk([CYLINDER], [BOX]) and needs_gjk([SPHERE], [CONVEX])
    assert not needs_gjk([SPHERE, CAPSULE, BOX], [BOX, BOX, HALFSPACE])
    urdf = tmp_path / "c.urdf"
    urdf.write_text(
        '<robot name="c"><link name="base"/><link name="a"><collision><geometry>'
        '<cylinder radius="0.05" length="0.4"/></geometry></collision></link>'
        '<joint name="j" type="revolute"><parent link="base"/><child link="a"/>'
        '<axis xyz="0 0 1"/><limit lower="-1" upper="1"/></joint></robot>'
    )
    sc = tmp_path / "c.yaml"
    sc.write_text(
        "name: c\nrobot: {urdf: c.urdf}\nscene:\n  obstacles:\n"
        "    - {name: b, type: box, center: [1, 0, 0], size: [0.1, 0.1, 0.1]}\n"
        "start: [0]\ngoal: [0.5]\n"
    )
    assert nopath.load_scenario(sc).sdf._gjk is True


# ------------------------------------------------------------------ words
def test_unknown_components_are_marked_unfinished():
    cert = nopath.certify("4dof-link2", config=nopath.CertifyConfig(max_edges=2000, witness_time=0))
    assert cert.verdict == "unknown"
    text = format_certificate(cert, "4dof-link2")
    rows = [r for r in text.splitlines() if r.startswith("    #")]
    assert rows and all("unfinished" in r and "(odd)" not in r for r in rows if "so far" in r)
    assert "separating" not in " ".join(rows).replace("not separating", "")
    assert "nothing above is a verdict" in text


def test_the_lambda_max_warning_is_advice_or_silence():
    cfg = nopath.CertifyConfig(witness_time=0)
    cert = nopath.certify("4dof-link2", config=cfg)  # resolution 0.1 > lambda_max 0.049
    text = format_certificate(cert)
    assert "WARNING" not in text
    flat = " ".join(text.split())
    advice = flat[flat.index("advice") : flat.index(" segment ")]
    assert "--resolution 0.049" in advice and "--prove" in advice
    proven = nopath.certify("4dof-link2", config=nopath.CertifyConfig(witness_time=0, prove=True))
    assert proven.proof.proven and "advice" not in format_certificate(proven)


def test_culprits_are_not_called_a_removal_list():
    cert = nopath.certify("planar-2dof", config=nopath.CertifyConfig(witness_time=0))
    text = format_certificate(cert)
    assert "move or remove culprits" not in text
    assert "one alone need not" in text and "nopath explain" in text


@pytest.mark.parametrize(
    ("m", "words"), [(7e-5, "0.07 mm"), (0.0036, "3.6 mm"), (0.05, "5 cm"), (2.5, "2.5 m")]
)
def test_lengths_read_as_a_roboticist_reads_them(m, words):
    assert length_words(m) == words


# ------------------------------------------------------------------ small things
def test_python_dash_m_nopath():
    p = subprocess.run(
        [sys.executable, "-m", "nopath", "--version"], capture_output=True, text=True, timeout=120
    )
    assert p.returncode == 0 and p.stdout.startswith("nopath ")


def test_a_problem_prints_on_one_line():
    p = nopath.load_scenario("4dof-link2").problem()
    text = repr(p)
    assert "\n" not in text and text.startswith("Problem('4dof-link2', 4 DOF")


def test_scenarios_lists_whole_descriptions_and_costs(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    desc = nopath.load_scenario("4dof-link2").description
    assert " ".join(desc.split()[-6:]) in " ".join(out.split())  # not cut at 90 characters
    assert "cost: about half a minute" in " ".join(out.split())


def test_a_yaml_error_names_the_file_line_and_column(tmp_path):
    bad = tmp_path / "s.yaml"
    bad.write_text("name: x\nrobot: [unclosed\n")
    with pytest.raises(InputError) as e:
        nopath.load_scenario(bad)
    msg = str(e.value)
    assert str(bad) in msg and "line 3, column 1" in msg and "<unicode string>" not in msg


def test_explain_shows_progress(capsys):
    assert main(["explain", "planar-2dof", "--max-size", "1", "--time", "30"]) == 0
    err = capsys.readouterr().err
    assert "explain: certifying the problem first" in err and "explain: set 1 of at most" in err


def test_the_trace_progress_line_gives_scale_and_outlook(capsys):
    from types import SimpleNamespace

    from nopath.cli.main import _Progress

    p = _Progress(across=24)
    p.t0 -= 10.0  # as if 10 s in: lines are due
    for layer, frontier in enumerate([100, 400, 900, 800, 600, 400]):
        p.last = -100.0
        p(SimpleNamespace(layer=layer, edges=1000 * layer, frontier=frontier, fn_evals=5))
    lines = capsys.readouterr().err.strip().splitlines()
    assert all("the joint box is ~24 layers across" in r for r in lines)
    assert "still growing" in lines[3]
    # 900 -> 400 over three layers: about 167 a layer, 400 left: ~2 layers to go
    assert "shrinking, ~2 layers to go" in lines[-1]
