"""An infeasibility proof that holds at every resolution, exported and re-checked independently.

python examples/05_prove_and_verify.py      (the verifier needs coal: pip install ".[verify]")
"""

import tempfile
from pathlib import Path

import nopath
from nopath.proof import verify_proof, write_proof

scenario = nopath.load_scenario("planar-2dof")
cert = nopath.certify(scenario, config=nopath.CertifyConfig(prove=True, witness_time=0))
proof = cert.proof
print("verdict:", cert.verdict, "| proven at every resolution:", proof.proven)
if proof.proven:
    print(
        f"  level set at depth {proof.epsilon:.3g} m, {proof.leaves:,} cells checked, "
        f"worst bound {proof.worst_margin:+.2g} m"
    )
    with tempfile.TemporaryDirectory() as tmp:
        path = write_proof(Path(tmp) / "planar-2dof.proof.npz", proof, scenario)
        try:
            report = verify_proof(path)
        except nopath.InputError as exc:  # coal is the `verify` extra
            print("not verified:", exc)
        else:
            print("independent verifier:", "holds" if report.ok else f"FAILS: {report.failed}")
            for check in report.checks:
                print(f"  {check.name:8s} {check.detail}")
else:
    print("  not proven:", proof.failed)
