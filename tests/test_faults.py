"""Faults: ``nopath batch`` killed with SIGKILL mid-run and resumed loses and repeats nothing.

The oracle is an uninterrupted run of the same command: after any number of kills (each when
the results file has reached a seeded random length, so every kill lands mid-batch) and a torn
last line written by hand, the resumed runs end with every query answered exactly once, each
answer equal to the uninterrupted run's.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import nopath
from nopath.batch import random_free_pairs

N = 24


def _queries(path: Path) -> list[str]:
    problem = nopath.load_scenario("4dof-link2").problem()
    pairs = random_free_pairs(problem, N, seed=7)
    ids = []
    with path.open("w") as fh:
        for i, (s, g) in enumerate(pairs):
            fh.write(
                json.dumps(
                    {"id": f"q{i}", "start": list(map(float, s)), "goal": list(map(float, g))}
                )
                + "\n"
            )
            ids.append(f"q{i}")
    return ids


def _cmd(queries: Path, out: Path) -> list[str]:
    return [
        sys.executable,
        "-m",
        "nopath.cli.main",
        "batch",
        "4dof-link2",
        str(queries),
        "-o",
        str(out),
        "--quiet",
    ]


def _answers(path: Path) -> dict[str, tuple]:
    out: dict[str, tuple] = {}
    for line in path.read_text().splitlines():
        d = json.loads(line)
        assert d["id"] not in out, f"{d['id']} answered twice"
        out[d["id"]] = (d["verdict"], tuple(d["culprits"]), d["incomplete"], d["parity_crossings"])
    return out


def _lines(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.exists() else 0


def test_batch_killed_anywhere_and_resumed_answers_every_query_once(tmp_path):
    queries = tmp_path / "q.jsonl"
    ids = _queries(queries)
    ref = tmp_path / "ref.jsonl"
    subprocess.run(_cmd(queries, ref), check=True, timeout=600)
    want = _answers(ref)
    assert sorted(want) == sorted(ids)

    out = tmp_path / "out.jsonl"
    rng = np.random.default_rng(11)
    targets = sorted(set(rng.integers(1, N, 4).tolist()))
    kills = 0
    for target in targets:
        if _lines(out) >= target:
            continue
        proc = subprocess.Popen(
            _cmd(queries, out), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE
        )
        deadline = time.time() + 300
        while _lines(out) < target and proc.poll() is None and time.time() < deadline:
            time.sleep(0.02)
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            kills += 1
            assert 0 < _lines(out) < N, "each kill lands mid-batch"
    assert kills >= 2, "the batch finished before it could be killed"
    # a torn last line, as a kill during a write leaves it: detected, dropped and redone
    done = _lines(out)
    with out.open("ab") as fh:
        fh.write(b'{"id": "q' + str(N - 1).encode() + b'", "problem": "4dof-link2", "verd')
    rc = subprocess.run(_cmd(queries, out), timeout=600).returncode
    assert rc == 0
    got = _answers(out)
    assert sorted(got) == sorted(ids), "every query answered"
    assert got == want, "the resumed answers equal the uninterrupted run's"
    assert _lines(out) == N and done < N


@pytest.mark.parametrize("garbage", [b"not json at all\n", b'{"id": 3}\n'])
def test_a_results_file_with_a_foreign_line_is_refused_not_parsed(tmp_path, garbage):
    queries = tmp_path / "q.jsonl"
    _queries(queries)
    out = tmp_path / "out.jsonl"
    out.write_bytes(garbage)
    p = subprocess.run(_cmd(queries, out), capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "not a result line" in p.stderr
    assert out.read_bytes() == garbage, "the file is not appended to"


def test_ctrl_c_during_batch_ends_cleanly_and_keeps_the_results(tmp_path):
    queries = tmp_path / "q.jsonl"
    ids = _queries(queries)
    out = tmp_path / "out.jsonl"
    proc = subprocess.Popen(_cmd(queries, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 300
    while _lines(out) < 2 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    assert proc.poll() is None, "the batch ended before Ctrl-C"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert b"interrupted" in err and b"Traceback" not in err
    kept = _answers(out)
    assert 2 <= len(kept) < N
    assert subprocess.run(_cmd(queries, out), timeout=600).returncode == 0
    assert sorted(_answers(out)) == sorted(ids)
