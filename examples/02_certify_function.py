"""Certify separation for any function of the configuration: here a 3-D analytic obstacle region.

The region is a closed spherical shell around the start (so the goal is unreachable) plus a ball
the segment passes through (not a culprit). ``fn`` returns values and obstacle ids.

    python examples/02_certify_function.py
"""

import numpy as np

import nopath


def fn(Q: np.ndarray):
    shell = np.abs(np.linalg.norm(Q - [-0.3, 0.0, 0.0], axis=1) - 0.5) - 0.15
    ball = np.linalg.norm(Q - [0.75, 0.0, 0.0], axis=1) - 0.12
    values = np.minimum(shell, ball)
    return values, np.where(shell <= ball, 0, 1)


cert = nopath.certify_function(
    fn,
    lower=[-1.2, -1.2, -1.2],
    upper=[1.2, 1.2, 1.2],
    start=[-0.3, 0, 0],
    goal=[1.05, 0, 0],
    resolution=0.08,
    rays=10,
    obstacle_names=["shell", "ball"],
)
print(cert.verdict, cert.culprits)  # infeasible ['shell']
