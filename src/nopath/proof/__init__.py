"""Resolution-free proofs of infeasibility and their independent verifier.

:func:`prove` searches for a proof (``docs/proofs.md``); :func:`write_proof` exports it;
:func:`verify_proof` (``nopath verify``) re-checks an exported proof from scratch with coal.
"""

from nopath.proof.export import model_digest, read_proof, write_proof
from nopath.proof.prover import Proof, ProofConfig, ProofData, prove
from nopath.proof.verify import Check, VerifyReport, verify_proof

__all__ = [
    "Check",
    "Proof",
    "ProofConfig",
    "ProofData",
    "VerifyReport",
    "model_digest",
    "prove",
    "read_proof",
    "verify_proof",
    "write_proof",
]
