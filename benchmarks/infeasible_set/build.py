"""Build and label the certified-infeasible arm benchmark from MotionBenchMaker's families.

1. ``nopath mbm``'s generator writes the problems (scenarios + queries.jsonl) under
   ``OUT/problems``: every family and robot asked for, ``-n`` per family, with the narrowed
   variants and controls it can make.
2. Each problem is labelled by ``nopath batch SCENARIO QUERY -o OUT/batch/<id>.jsonl --witness
   always`` (one query per scenario, a results file each, as batch answers one scenario a file;
   resumable: ids already in the results are skipped).
3. Beside the label, the same run measures a planner: ``nopath plan SCENARIO --planner
   rrtconnect --time T`` (OMPL's RRT-Connect, default 10 s a problem). A path it finds for a
   problem batch left ``unknown`` makes the label ``feasible`` (nopath plan re-checks it).
4. Each problem still ``unknown`` gets a longer ``nopath plan`` (``--search-time``, default
   40 s, restarts with new seeds); a path makes it ``feasible``.
5. ``OUT/labels.jsonl`` (one line per problem: label, culprits, reason, seconds, planner) and
   ``OUT/summary.json`` / ``OUT/summary.md`` (counts per family, robot and variant; planner
   timeouts on the infeasible labels and their cost against nopath's time), stamped with the
   machine and versions.

Run:  python benchmarks/infeasible_set/build.py [--robots ur5:4 panda:2] [-n 2]
      [--max-seconds 300] [--witness-time 15 --witness-first 10] [--rrt-time 10] [--search-time 40]
      [--out benchmarks/infeasible_set/run]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path


def _run(cmd: list[str], timeout: float) -> tuple[int, str, float]:
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        return p.returncode, p.stdout, time.perf_counter() - t0
    except subprocess.TimeoutExpired:
        return 124, "", time.perf_counter() - t0


def _done(path: Path) -> dict[str, dict]:
    out = {}
    if path.is_file():
        for line in path.read_text().splitlines():
            try:
                d = json.loads(line)
            except json.JSONDecodeError:
                continue
            out[str(d.get("id"))] = d
    return out


def main() -> int:
    from nopath.bench.mbm import FAMILIES, generate
    from nopath.bench.table1 import stamp

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--robots",
        nargs="+",
        default=["ur5:4", "panda:2"],
        help="ROBOT or ROBOT:N (nominal problems per family; default -n)",
    )
    ap.add_argument("--families", nargs="+", default=sorted(FAMILIES))
    ap.add_argument(
        "--panda-families",
        nargs="+",
        default=[f for f in sorted(FAMILIES) if f.startswith("bookshelf")],
        help="the Panda's families (default: the bookshelves; example-robot-data's Panda "
        "reaches almost none of the box, cage and table goals, see the dataset card)",
    )
    ap.add_argument("-n", type=int, default=2, help="nominal problems per family and robot")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-seconds", type=float, default=300.0, help="trace budget a problem")
    ap.add_argument(
        "--witness-time", type=float, default=15.0, help="nopath's path search a problem (s)"
    )
    ap.add_argument(
        "--witness-first",
        type=float,
        default=10.0,
        help="of it, seconds before tracing (a path found first skips the trace)",
    )
    ap.add_argument("--rrt-time", type=float, default=10.0, help="RRT-Connect budget a problem")
    ap.add_argument(
        "--search-time",
        type=float,
        default=40.0,
        help="a longer nopath plan on each problem still unknown (s; 0 skips it)",
    )
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent / "run"))
    args = ap.parse_args()
    out = Path(args.out)
    probs = out / "problems"
    t_start = time.perf_counter()
    if not (probs / "queries.jsonl").is_file():
        skipped = []
        for item in args.robots:
            robot, _, count = item.partition(":")
            fams = args.panda_families if robot == "panda" else args.families
            for fam in fams:
                res = generate(fam, robot, int(count or args.n), probs, seed=args.seed)
                skipped += res.skipped
                print(f"{fam}/{robot}: {len(res.problems)} problems", flush=True)
        (out / "skipped.txt").write_text("\n".join(skipped) + "\n")
    problems = [json.loads(s) for s in (probs / "queries.jsonl").read_text().splitlines()]
    (out / "batch").mkdir(parents=True, exist_ok=True)
    plans = out / "plans.jsonl"
    done_p = _done(plans)
    for k, p in enumerate(problems):
        scen = probs / p["scenario"]
        batch = out / "batch" / f"{p['id']}.jsonl"  # batch answers one scenario a file
        if p["id"] not in _done(batch):
            q = out / "q.jsonl"
            q.write_text(json.dumps({"id": p["id"], "start": p["start"], "goal": p["goal"]}) + "\n")
            cmd = [
                sys.executable,
                "-m",
                "nopath.cli.main",
                "batch",
                str(scen),
                str(q),
                "-o",
                str(batch),
            ]
            cmd += ["--witness", "always", "--max-seconds", str(args.max_seconds), "--quiet"]
            cmd += ["--witness-time", str(args.witness_time)]
            cmd += ["--witness-first", str(args.witness_first)]
            rc, _, secs = _run(cmd, args.max_seconds * 3 + 120)
            if rc != 0:
                with batch.open("a") as f:
                    f.write(json.dumps({"id": p["id"], "verdict": "error", "rc": rc}) + "\n")
            with (out / "seconds.jsonl").open("a") as f:
                f.write(json.dumps({"id": p["id"], "seconds": secs}) + "\n")
        if p["id"] not in done_p:
            d, secs = _plan(scen, args.rrt_time)
            d = {"id": p["id"], "found": d.get("found"), "seconds": secs, "path": d.get("path")}
            with plans.open("a") as f:
                f.write(json.dumps(d) + "\n")
        print(f"[{k + 1}/{len(problems)}] {p['id']}", flush=True)
    if args.search_time > 0:
        _search(out, problems, args.search_time)
    _summarise(out, problems, stamp(), time.perf_counter() - t_start)
    return 0


def _plan(scen: Path, seconds: float) -> tuple[dict, float]:
    cmd = [sys.executable, "-m", "nopath.cli.main", "plan", str(scen), "--planner", "rrtconnect"]
    rc, stdout, secs = _run([*cmd, "--time", str(seconds), "--json"], seconds * 3 + 60)
    try:
        return json.loads(stdout), secs
    except json.JSONDecodeError:
        return {"found": None, "rc": rc}, secs


def _search(out: Path, problems: list[dict], seconds: float) -> None:
    """Step 4: a longer ``nopath plan`` (restarts with new seeds) on each problem that is still
    unknown after steps 2 and 3 (``OUT/search.jsonl``, resumable)."""
    plans, found = _done(out / "plans.jsonl"), _done(out / "search.jsonl")
    for p in problems:
        verdict = _done(out / "batch" / f"{p['id']}.jsonl").get(p["id"], {}).get("verdict")
        if verdict != "unknown" or plans.get(p["id"], {}).get("found") or p["id"] in found:
            continue
        d, secs = _plan(out / "problems" / p["scenario"], seconds)
        row = {"id": p["id"], "found": d.get("found"), "seconds": secs, "path": d.get("path")}
        row["attempts"] = d.get("attempts")
        with (out / "search.jsonl").open("a") as f:
            f.write(json.dumps(row) + "\n")
        print(f"search {p['id']}: {'path' if row['found'] else 'none'} {secs:.0f} s", flush=True)


def _summarise(out: Path, problems: list[dict], machine: dict, seconds: float) -> None:
    batch = {}
    for f in sorted((out / "batch").glob("*.jsonl")):
        batch.update(_done(f))
    plans = _done(out / "plans.jsonl")
    search = _done(out / "search.jsonl")
    secs = _done(out / "seconds.jsonl")
    labels = []
    for p in problems:
        b, pl = batch.get(p["id"], {}), plans.get(p["id"], {})
        proof = b.get("proof") or {}
        label, evidence, path = b.get("verdict"), "nopath batch", b.get("path")
        if label == "unknown" and pl.get("found"):
            # nopath plan re-checks its path densely with nopath's signed distance
            label, evidence, path = "feasible", "RRT-Connect path re-checked by nopath plan", None
            path = pl.get("path")
        elif label == "unknown" and search.get(p["id"], {}).get("found"):
            found = search[p["id"]]
            label = "feasible"
            evidence = f"nopath plan path ({found['attempts']} attempts, {found['seconds']:.0f} s)"
            path = found["path"]
        elif label == "infeasible" and pl.get("found"):
            label, evidence = "conflict", "nopath batch: infeasible; nopath plan: a path"
        labels.append(
            {
                "id": p["id"],
                "family": p["family"],
                "robot": p["robot"],
                "variant": p["variant"],
                "label": label,
                "evidence": evidence,
                "proven": bool(proof.get("proven")),
                "culprits": b.get("culprits", []),
                "reason": b.get("incomplete") if label == "unknown" else None,
                "nopath_seconds": secs.get(p["id"], {}).get("seconds"),
                "rrtconnect": {"found": pl.get("found"), "seconds": pl.get("seconds")},
                "start": p["start"],
                "goal": p["goal"],
                "path": path,
            }
        )
    with (out / "labels.jsonl").open("w") as f:
        for row in labels:
            f.write(json.dumps(row) + "\n")
    counts = Counter((r["family"], r["robot"], r["variant"], r["label"]) for r in labels)
    infeasible = [r for r in labels if r["label"] == "infeasible"]
    timeouts = [r for r in infeasible if not r["rrtconnect"]["found"]]
    summary = {
        "machine": machine,
        "seconds_this_invocation": seconds,  # a resumed run counts only its own part
        "problems": len(labels),
        "labels": Counter(r["label"] for r in labels),
        "by_family": {" / ".join(k): n for k, n in sorted(counts.items())},
        "rrtconnect_on_infeasible": {
            "problems": len(infeasible),
            "timed_out": len(timeouts),
            "planner_seconds": sum(r["rrtconnect"]["seconds"] or 0 for r in timeouts),
            "nopath_seconds": sum(r["nopath_seconds"] or 0 for r in infeasible),
        },
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, default=str) + "\n")
    lines = ["| family | robot | variant | label | problems |", "|---|---|---|---|---|"]
    lines += [f"| {f} | {r} | {v} | {lab} | {n} |" for (f, r, v, lab), n in sorted(counts.items())]
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print(json.dumps(summary, indent=1, default=str))


if __name__ == "__main__":
    sys.exit(main())
