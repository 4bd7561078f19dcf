"""Certification: seeds, parity walks, tracing, attribution and the verdict, as named stages.

:func:`certify` is the front door; :func:`certify_problem` the pipeline itself
(:mod:`nopath.certificate.pipeline` lists its stages). Why an answer can be ``unknown``:
:mod:`nopath.certificate.reasons`.
"""

from nopath.certificate.api import certify, certify_function
from nopath.certificate.config import PARITY_MODES, CertifyConfig
from nopath.certificate.memory import PeakMemory
from nopath.certificate.pipeline import certify_problem
from nopath.certificate.reasons import UNKNOWN_REASONS
from nopath.certificate.result import VERDICTS, Certificate, Component

__all__ = [
    "PARITY_MODES",
    "UNKNOWN_REASONS",
    "VERDICTS",
    "Certificate",
    "CertifyConfig",
    "Component",
    "PeakMemory",
    "certify",
    "certify_function",
    "certify_problem",
]
