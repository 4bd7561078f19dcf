"""The answer in 3-D: a self-contained HTML report, and (with the view extra) a live view.

python examples/06_report_and_view.py [--live]     (--live needs viser: pip install ".[view]")
"""

import sys

import nopath

scenario = nopath.load_scenario("4dof-link2")
# stream=True keeps the traced crossing points: the report draws them as a C-space point cloud
cert = nopath.certify(scenario, config=nopath.CertifyConfig(stream=True, witness_time=0))
exp = nopath.explain(scenario, certificate=cert, time=20)
view = nopath.build_view(scenario, cert, explanation=exp)
print(f"{cert.verdict}; culprits {', '.join(cert.culprits)}")
print("removal sets:", "; ".join(f"{' + '.join(r.removed)}: {r.words}" for r in view.removals))
path = nopath.write_report("4dof-link2-report.html", view)
print(f"report written to {path} (open it in a browser; it needs no network)")

if "--live" in sys.argv:
    live = nopath.LiveView(view, port=0)  # 0: any free port
    print(f"live view at {live.url}; Ctrl-C stops it")
    try:
        import time

        while True:
            time.sleep(1)
    except KeyboardInterrupt:
        live.stop()
