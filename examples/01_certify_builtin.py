"""Certify a built-in scenario and read the answer programmatically.

python examples/01_certify_builtin.py
"""

import nopath

cert = nopath.certify("planar-2dof")
print("verdict :", cert.verdict)
print("culprits:", ", ".join(cert.culprits) or "-")
for c in cert.components:
    print(f"  component {c.id}: crossings {c.crossings}, separating {c.separating}, {c.obstacles}")
print("timings :", {k: round(v, 3) for k, v in cert.timings.items()})
