"""The ``nopath`` command line: exit codes, JSON output, one-line errors, plots."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from nopath._version import __version__
from nopath.cli.main import main


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0
    assert __version__ in capsys.readouterr().out


def test_help_lists_commands(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    assert "certify" in out


def test_certify_text_leads_with_verdict_and_culprits(capsys):
    assert main(["certify", "planar-2dof", "--quiet"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("planar-2dof: INFEASIBLE")
    assert out[1].startswith("Culprits: ")
    assert set(out[1].removeprefix("Culprits: ").split(", ")) == {"disk_upper", "disk_lower"}
    text = "\n".join(out)
    for word in ("resolution", "circumradius", "lambda_max", "crossings", "timings"):
        assert word in text


def test_certify_json(capsys):
    assert main(["certify", "planar-2dof", "--json", "--seed", "3"]) == 0
    captured = capsys.readouterr()
    d = json.loads(captured.out)
    assert d["verdict"] == "infeasible"
    assert set(d["culprits"]) == {"disk_upper", "disk_lower"}
    assert d["lambda_max"] > 0 and d["seed"] == 3
    assert captured.err == ""  # no progress line under --json


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["certify", "no-such-scenario"], "unknown scenario"),
        (["certify", "planar-2dof", "--resolution", "0"], "resolution"),
        (["certify", "planar-2dof", "--rays", "-2"], "rays"),
        (["certify", "planar-2dof", "--max-edges", "0"], "max-edges"),
        (["certify", "planar-2dof", "--max-memory", "0"], "max-memory"),
    ],
)
def test_bad_input_exit_2_one_line(argv, message, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err


def test_memory_budget_ends_unknown_not_in_an_error(capsys):
    argv = ["certify", "planar-2dof", "--json", "--max-memory", "1e-6", "--witness-time", "0"]
    assert main(argv) == 5  # unknown has its own exit status
    d = json.loads(capsys.readouterr().out)
    assert d["verdict"] == "unknown" and d["incomplete"] == "max_memory"


def test_unknown_scenario_lists_builtins(capsys):
    assert main(["certify", "nope"]) == 2
    assert "planar-2dof" in capsys.readouterr().err


def test_console_script_exit_code_and_no_traceback():
    proc = subprocess.run(
        [sys.executable, "-m", "nopath.cli.main", "certify", "missing.yaml"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr


def test_plot_writes_png(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    out = tmp_path / "cspace.png"
    assert main(["certify", "planar-2dof", "--quiet", "--plot", str(out)]) == 0
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_plot_without_matplotlib_names_the_extra(tmp_path, capsys, monkeypatch):
    import builtins

    real_import = builtins.__import__

    def fake_import(name, *args, **kwargs):
        if name == "matplotlib" or name.startswith("matplotlib."):
            raise ImportError("no matplotlib")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", fake_import)
    assert main(["certify", "planar-2dof", "--plot", str(tmp_path / "x.png")]) == 2
    assert "nopath[plot]" in capsys.readouterr().err


def test_scenarios_lists_a_builtin_whose_robot_is_missing_with_the_extra(capsys, monkeypatch):
    """Without example-robot-data, ``panda-jar`` is listed as unavailable, with the extra that
    installs it, and the other built-ins are listed as usual."""
    from nopath.model import meshes

    monkeypatch.setattr(meshes, "find_package", lambda name, search: None)
    assert main(["scenarios"]) == 0
    lines = {ln.split()[0]: ln for ln in capsys.readouterr().out.splitlines() if ln.strip()}
    assert "unavailable here: pip install 'nopath[robots]'" in lines["panda-jar"]
    assert "2 DOF" in lines["planar-2dof"]


def test_scenarios_lists_builtins(capsys):
    assert main(["scenarios"]) == 0
    assert "planar-2dof" in capsys.readouterr().out


def test_bench_command_end_to_end(tmp_path, capsys):
    argv = ["bench", "planar-2dof", "--trials", "1", "--witness-time", "0.5", "--no-svm"]
    assert main([*argv, "--out", str(tmp_path)]) == 0
    d = json.loads((tmp_path / "table1.json").read_text())
    assert [s["name"] for s in d["scenarios"]] == ["planar-2dof"]
    assert d["stamp"]["cpu"]
    assert "planar-2dof" in (tmp_path / "table1.md").read_text()


def test_bench_bad_trials_exit_2(capsys):
    assert main(["bench", "planar-2dof", "--trials", "0"]) == 2
    assert "trials" in capsys.readouterr().err


@pytest.mark.parametrize("flag", ["--proof", "--plot", "--path"])
def test_an_output_path_that_cannot_be_written_is_refused_before_any_work(flag, tmp_path, capsys):
    """A missing folder, or a folder given as the file: exit 2 at once, naming the flag, not a
    traceback after the work."""
    missing = str(tmp_path / "no_such_folder" / "out.json")
    assert main(["certify", "planar-2dof", flag, missing]) == 2
    out = capsys.readouterr()
    assert f"{flag}: folder" in out.err and "does not exist" in out.err
    assert "Traceback" not in out.err and "tracing" not in out.err  # nothing was certified
    assert main(["certify", "planar-2dof", flag, str(tmp_path)]) == 2
    assert "is a folder" in capsys.readouterr().err
