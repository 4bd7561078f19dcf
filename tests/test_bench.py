"""The Table I harness (``nopath bench``): end to end on planar-2dof, argument errors, rendering."""

from __future__ import annotations

import argparse
import json

import pytest

from nopath import InputError, builtin_names
from nopath.bench.table1 import (
    ARTEFACT_FLAG,
    GRID_FLAG,
    PAPER_TABLE1,
    BenchConfig,
    TrialResult,
    _flags,
    default_scenarios,
    format_markdown,
    paper_row,
)
from nopath.cli.bench import add_bench_arguments, run_bench_command


def _args(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="nopath bench")
    add_bench_arguments(parser)
    return parser.parse_args(argv)


def _trial(verdict: str, seed: int = 0) -> TrialResult:
    return TrialResult(seed, verdict, [], 0.0, 0.0, 1.0, 0, 0, 0, None)


def test_bench_end_to_end_planar(tmp_path, capsys):
    argv = ["planar-2dof", "--trials", "1", "--witness-time", "1", "--svm-time", "5"]
    assert run_bench_command(_args([*argv, "--out", str(tmp_path), "--threads", "1"])) == 0
    payload = json.loads((tmp_path / "table1.json").read_text())
    for key in ("stamp", "config", "units", "scenarios"):
        assert key in payload, f"table1.json lacks {key!r}"
    st = payload["stamp"]
    assert st["threads"] == 1, st
    for key in ("cpu", "date", "versions"):
        assert st[key], f"stamp lacks {key!r}: {st}"
    for pkg in ("python", "numpy", "numba", "nopath", "ompl", "scikit-learn"):
        assert pkg in st["versions"], st["versions"]
    (row,) = payload["scenarios"]
    assert row["name"] == "planar-2dof" and row["dof"] == 2
    assert row["verdict"] == "infeasible", row["verdicts"]
    assert set(row["culprits"]) == {"disk_upper", "disk_lower"}, row["culprits"]
    for key in ("seed_s", "trace_s", "total_s", "edges", "fn_evals"):
        assert row[key]["n"] == 1 and row[key]["mean"] >= 0, (key, row[key])
    assert row["edges"]["mean"] > 0 and row["cold_s"] > 0
    assert len(row["trials"]) == 1 and row["trials"][0]["seed"] == 0
    assert {"found", "time", "min_clearance_bound"} <= set(row["witness"]), row["witness"]
    assert row["grid"]["connected"] is False, row["grid"]
    assert {"proved", "time"} <= set(row["svm"]), row["svm"]
    assert row["paper"] is None and row["ratio_paper_total_over_ours"] is None
    assert row["flags"] == [], row["flags"]
    assert row["incomplete"] == [], row["incomplete"]
    md = (tmp_path / "table1.md").read_text()
    rows = [ln for ln in md.splitlines() if ln.startswith("| planar-2dof |")]
    assert len(rows) == 1, md
    assert rows[0].count("|") == 22, rows[0]
    assert "| paper total |" in md and "ratio" in md
    assert "| planar-2dof |" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, match",
    [
        (["no-such-scenario"], "unknown scenario"),
        (["planar-2dof", "--trials", "0"], "--trials"),
        (["planar-2dof", "--witness-time", "0"], "--witness-time"),
        (["planar-2dof", "--svm-time", "-1"], "--svm-time"),
        (["planar-2dof", "--max-seconds", "0"], "--max-seconds"),
        (["planar-2dof", "--resolution", "0"], "--resolution"),
        (["planar-2dof", "--rays", "-1"], "--rays"),
        (["planar-2dof", "--threads", "0"], "--threads"),
        (["planar-2dof", "--max-edges", "0"], "--max-edges"),
        (["planar-2dof", "--planner", "astar"], "unknown planner"),
    ],
)
def test_bad_arguments_raise_input_error(argv, match, tmp_path):
    with pytest.raises(InputError, match=match):
        run_bench_command(_args([*argv, "--out", str(tmp_path)]))
    assert not (tmp_path / "table1.json").exists()


def test_bench_config_validates():
    with pytest.raises(InputError, match="--trials"):
        BenchConfig(trials=0)
    assert BenchConfig().trials >= 1


def test_paper_rows_and_default_scenarios():
    assert len(PAPER_TABLE1) == 8
    assert paper_row("packbot-near-alt2").label == "Packbot (near)"
    assert paper_row("packbot-far-alt").label == "Packbot (far)"
    assert paper_row("4dof-link2").total == 5.62
    assert paper_row("planar-2dof") is None
    names = default_scenarios()
    assert "planar-2dof" not in names
    assert set(names) <= set(builtin_names()), names
    assert all(paper_row(n) is not None for n in names), names


def test_flags_make_disagreements_visible():
    path = {"found": True, "time": 0.1, "min_clearance_bound": 0.01}
    assert ARTEFACT_FLAG in _flags([_trial("infeasible")], path, None, None)
    grid = {"connected": True, "time": 0.1, "vertices": 10}
    assert any(GRID_FLAG in f for f in _flags([_trial("infeasible")], None, grid, None))
    grid = {"connected": False, "time": 0.1, "vertices": 10}
    assert any(GRID_FLAG in f for f in _flags([_trial("not_separated")], None, grid, None))
    assert _flags([_trial("infeasible")], {"found": False}, grid, None) == []
    mixed = _flags([_trial("infeasible", 0), _trial("not_separated", 1)], None, None, None)
    assert any("depends on the seed" in f for f in mixed), mixed


def test_markdown_marks_flags_and_paper_columns():
    stat = {"mean": 1.0, "std": 0.1, "n": 3}
    row = {
        "name": "4dof-link2",
        "dof": 4,
        "resolution": 0.1,
        "verdict": "infeasible",
        "verdicts": ["infeasible"] * 3,
        "incomplete": [],
        "culprits": ["frame_top"],
        "seed_s": stat,
        "trace_s": stat,
        "total_s": {"mean": 2.0, "std": 0.1, "n": 3},
        "edges": stat,
        "fn_evals": stat,
        "cold_s": 3.0,
        "cold_process_first": True,
        "witness": {"found": True, "time": 0.5, "min_clearance_bound": 0.002},
        "grid": {"connected": None, "time": 0.0, "vertices": None, "error": "too large"},
        "svm": {"proved": False, "time": 5.0, "path_found": False},
        "flags": [ARTEFACT_FLAG],
        "paper": {
            "tracing": 5.12,
            "tracing_std": 0.03,
            "seed": 0.5,
            "total": 5.62,
            "total_std": 0.02,
            "svm": 52.63,
            "svm_std": 4.9,
        },
        "ratio_paper_total_over_ours": 2.81,
    }
    payload = {
        "stamp": {"date": "d", "cpu": "c", "cpu_count": 2, "threads": 2, "versions": {"x": "1"}},
        "config": {
            "trials": 3,
            "planner": "rrtconnect",
            "witness_time": 10.0,
            "svm_time": 60.0,
            "max_seconds": 900.0,
        },
        "paper_hardware": "RTX 4060 GPU + 16-core CPU",
        "scenarios": [row],
    }
    md = format_markdown(payload)
    line = next(ln for ln in md.splitlines() if ln.startswith("| 4dof-link2 |"))
    for text in ("5.62±0.02", "52.63±4.90", "2.81", "too large", "no proof in 60 s", "3.00*"):
        assert text in line, (text, line)
    assert f"**{ARTEFACT_FLAG}**" in line
    assert "1.00±0.10" in line
