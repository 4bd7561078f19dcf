"""One Problem, every stage: certificate, witness path, dense lattice, and a removed obstacle.

python examples/04_problem_api.py
"""

import nopath

problem = nopath.load_scenario("planar-2dof").problem()  # validated once
print(problem.name, problem.dim, "DOF, obstacles:", ", ".join(problem.names))
print("collision model:", problem.model)

cert = nopath.certify(problem, config=nopath.CertifyConfig(witness_time=0))
print("certificate:", cert.verdict, cert.culprits)

grid = nopath.grid_connectivity(problem, resolution=0.05)
print("dense lattice at the same resolution:", "connected" if grid.connected else "disconnected")

# Without one of the two disks the pocket opens: the witness planner finds a verified path.
opened = problem.without(["disk_upper"])
try:
    res = nopath.plan(opened, time=2.0)
    print("without disk_upper:", "path found" if res.found else res.reason)
except nopath.InputError as exc:  # OMPL is the `plan` extra
    print("no witness search:", exc)
