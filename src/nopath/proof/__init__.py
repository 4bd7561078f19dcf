"""Resolution-free proofs of infeasibility and their independent verifier.

:func:`prove` searches for a proof (``docs/proofs.md``); :func:`write_proof` exports it;
:func:`verify_proof` (``nopath verify``) re-checks an exported proof from scratch with coal.
"""

from nopath.proof.prover import Proof, ProofConfig, ProofData, prove

__all__ = ["Proof", "ProofConfig", "ProofData", "prove"]
