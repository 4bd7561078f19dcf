"""Same inputs, same certificate: with 1 and 2 Numba threads, each in a fresh process.

The parallel kernels (sdf blocks, tracer passes) must not let the thread count or scheduling
change a single value: the tracer's dedup and unions run serially in slot order, and each
configuration's sdf is computed by one thread. Timings are the only fields allowed to differ.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

DATA = Path(__file__).resolve().parent / "data"

_SCRIPT = """
import json, sys
import numba
import nopath
from nopath.certificate import CertifyConfig
assert numba.get_num_threads() == int(sys.argv[2]), numba.get_num_threads()
prove = len(sys.argv) > 3 and sys.argv[3] == "prove"
cert = nopath.certify(sys.argv[1], seed=3, config=CertifyConfig(witness_time=0, prove=prove))
d = cert.to_dict()
d.pop("timings")
if d.get("proof"):
    d["proof"].pop("seconds", None)
    for a in d["proof"].get("attempts", []):
        a.pop("seconds", None)
if prove:  # the proof itself, array by array
    import hashlib
    data = cert.proof.data
    d["proof_arrays"] = {
        k: hashlib.sha256(v.tobytes()).hexdigest()
        for k, v in sorted(vars(data).items()) if hasattr(v, "tobytes")
    }
print(json.dumps(d, sort_keys=True))
"""


def _run(scenario: str, threads: int, *extra: str) -> dict:
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT, scenario, str(threads), *extra],
        capture_output=True,
        text=True,
        env=env,
        timeout=900,
        check=False,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("scenario", ["4dof-link3", str(DATA / "self_post.yaml")])
def test_same_certificate_with_one_and_two_threads(scenario):
    one = _run(scenario, 1)
    two = _run(scenario, 2)
    assert one == two
    assert one["verdict"] == "infeasible" and one["edges"] > 0


def test_same_proof_with_one_and_two_threads():
    one = _run("4dof-link2", 1, "prove")
    two = _run("4dof-link2", 2, "prove")
    assert one["proof"]["proven"] and one["proof_arrays"]
    assert one == two
