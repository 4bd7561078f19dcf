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


# ------------------------------------------------------------------ a worker lost on Dask
def test_a_dask_worker_killed_mid_batch_loses_nothing():
    """A worker process of a LocalCluster is killed with SIGKILL while it holds queries: Dask
    reschedules its tasks on the survivors, the run completes, and every answer equals the
    serial run's."""
    distributed = pytest.importorskip("distributed")
    from nopath.batch import cluster
    from nopath.batch.queries import Query
    from nopath.batch.runner import BatchOptions, run_serial

    problem = nopath.load_scenario("planar-2dof").problem()
    pairs = [(problem.start, problem.goal), *random_free_pairs(problem, 29, seed=11)]
    queries = [Query(id=i, start=s, goal=g) for i, (s, g) in enumerate(pairs)]
    serial: dict = {}
    run_serial(problem, queries, BatchOptions(), lambda q, r: serial.setdefault(q.id, r))
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as lc,
        distributed.Client(lc) as client,
    ):
        pids = client.run(os.getpid)  # worker address -> its process id
        killed: list[int] = []
        held: list[int] = []  # tasks the victim held when it was killed
        got: dict = {}

        def emit(q, rec):
            assert q.id not in got, f"query {q.id} answered twice"
            got[q.id] = rec
            if not killed:  # after the first chunk: kill a worker that holds the rest
                busy = client.processing()
                victim = max(busy, key=lambda w: len(busy[w]))
                held.append(len(busy[victim]))
                killed.append(pids[victim])
                os.kill(pids[victim], signal.SIGKILL)

        cluster.run_dask("planar-2dof", queries, BatchOptions(), client, emit, chunk=3)
    assert killed and held[0] > 0 and sorted(got) == sorted(serial)
    strip = ("timings", "fn_evals")
    for k, rec in serial.items():
        assert {a: b for a, b in got[k].items() if a not in strip} == {
            a: b for a, b in rec.items() if a not in strip
        }


# ------------------------------------------------------------------ Ctrl-C in certify and verify
def _interrupt_when(cmd: list[str], ready: bytes, tmp_path: Path) -> tuple[int, bytes]:
    """Start ``cmd``; send SIGINT to its process group (it and any worker processes) once its
    stderr has printed ``ready`` (the stage is under way); return its exit status and stderr."""
    err_path = tmp_path / "err.txt"
    with err_path.open("wb") as err:
        # its own process group, signalled whole, as a terminal's Ctrl-C is
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, start_new_session=True)
        deadline = time.time() + 300
        while ready not in err_path.read_bytes() and proc.poll() is None:
            assert time.time() < deadline, "the stage never started"
            time.sleep(0.05)
        assert proc.poll() is None, f"it ended before Ctrl-C: {err_path.read_bytes()[-2000:]}"
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=120)
    return proc.returncode, err_path.read_bytes()


def test_ctrl_c_during_certify_ends_cleanly(tmp_path):
    # a fine lattice on 4dof-link2 traces for a while; interrupted mid-trace
    cmd = [sys.executable, "-m", "nopath", "certify", "4dof-link2", "--resolution", "0.03"]
    cmd += ["--witness-time", "0"]
    rc, err = _interrupt_when(cmd, b"tracing: layer", tmp_path)
    assert rc == 130, err[-2000:]
    assert b"nopath: interrupted" in err and b"Traceback" not in err


def test_ctrl_c_during_verify_ends_cleanly(tmp_path):
    pytest.importorskip("coal", reason="the verifier needs coal (nopath[verify])")
    proof = tmp_path / "p.proof.npz"
    subprocess.run(
        [sys.executable, "-m", "nopath", "certify", "4dof-link3", "--proof", str(proof),
         "--quiet", "--witness-time", "0"],
        check=True, timeout=600, stdout=subprocess.DEVNULL,
    )  # fmt: skip
    cmd = [sys.executable, "-m", "nopath", "verify", str(proof)]
    rc, err = _interrupt_when(cmd, b"verify: cover", tmp_path)
    assert rc == 130, err[-2000:]
    assert b"nopath: interrupted" in err and b"Traceback" not in err


# ------------------------------------------------------------------ budgets that hold
#: A budget may be overrun by the work in flight when it is checked; generous here, measured
#: by benchmarks/budgets.py (README, Reliability).
OVERRUN = 1.5


@pytest.mark.parametrize("name", ["ur5-cabinet", "panda-jar"])
def test_time_and_memory_budgets_hold_on_6d_and_7d(name):
    from nopath.certificate import CertifyConfig

    try:
        problem = nopath.load_scenario(name).problem()
    except nopath.InputError as exc:  # panda-jar needs the robots extra
        pytest.skip(str(exc))
    c = nopath.certify(problem, config=CertifyConfig(max_seconds=2.0, witness_time=0))
    assert c.verdict == "unknown" and c.incomplete == "max_seconds"
    assert c.timings["trace"] <= 2.0 * OVERRUN
    gb = 0.25
    c = nopath.certify(
        problem, config=CertifyConfig(max_memory_bytes=int(gb * 2**30), witness_time=0)
    )
    assert c.verdict == "unknown" and c.incomplete == "max_memory"
    b = c.peak_rss.bytes
    assert (b["trace"] - b["seeding"]) / 2**30 <= gb * OVERRUN


def test_the_proof_budget_holds_on_5d():
    from nopath.certificate import CertifyConfig

    problem = nopath.load_scenario("ur5-cabinet-locked").problem()
    cfg = CertifyConfig(witness_time=0, prove=True, proof_time=3.0)
    c = nopath.certify(problem, config=cfg)
    assert c.verdict == "infeasible" and not c.proof.proven
    assert c.proof.failed.startswith("budget")
    assert c.timings["proof"] <= 3.0 * OVERRUN
