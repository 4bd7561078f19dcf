"""Certification: seeds, parity walks, tracing, attribution and the verdict, as named stages.

:func:`certify` is the front door; :func:`certify_problem` the pipeline itself
(:mod:`nopath.certificate.pipeline` lists its stages).
"""

from nopath.certificate.api import certify, certify_function
from nopath.certificate.config import PARITY_MODES, CertifyConfig
from nopath.certificate.pipeline import certify_problem
from nopath.certificate.result import VERDICTS, Certificate, Component

__all__ = [
    "PARITY_MODES",
    "VERDICTS",
    "Certificate",
    "CertifyConfig",
    "Component",
    "certify",
    "certify_function",
    "certify_problem",
]
