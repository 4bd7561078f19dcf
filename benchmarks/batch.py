"""Many queries of one scene: ``nopath.certify_many`` against separate ``nopath.certify`` calls.

Draws ``--queries`` random free (start, goal) pairs in the joint box (uniform, both ends with
fn > 0; ``nopath.batch.random_free_pairs``), then, in one process and in this order:

* B: ``certify_many`` on all of them with a fresh trace cache (witness off), first traces
  included;
* A: ``nopath.certify(problem.with_endpoints(s, g), config=CertifyConfig(witness_time=0))`` on
  the first ``--sample`` of them, one call each (the scenario's rays, early stop: what a user
  would run today). When the sample is smaller than the batch, the time of the separate calls
  for the whole batch is extrapolated from the sample's mean, and the JSON says so.

Reports the times, the speed-up (separate total / batch total), the verdict counts, whether
every sampled verdict and culprit list agrees, and the cache's counts. Compilation is warmed
first (one certify and one small batch on another scene).

Run:  python benchmarks/batch.py [SCENARIO] [--queries 1000] [--sample 200] [--threads 2]
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import stamp, write_result

import nopath
from nopath.batch import TraceCache, certify_many, random_free_pairs
from nopath.certificate import CertifyConfig


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario", nargs="?", default="4dof-link2")
    ap.add_argument("--queries", type=int, default=1000)
    ap.add_argument("--sample", type=int, default=200, help="separate certify calls measured")
    ap.add_argument("--seed", type=int, default=1, help="seed of the random pairs")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    cfg = CertifyConfig(witness_time=0)
    # warm the kernels (compilation or cache loading is not what is measured)
    warm = nopath.load_scenario("planar-2dof").problem()
    nopath.certify(warm, config=cfg)
    certify_many(warm, random_free_pairs(warm, 5, seed=0))

    problem = nopath.load_scenario(args.scenario).problem()
    pairs = random_free_pairs(problem, args.queries, seed=args.seed)
    sample = min(args.sample, len(pairs))

    cache = TraceCache()
    t0 = time.perf_counter()
    batch = certify_many(problem, pairs, cache=cache)
    t_batch = time.perf_counter() - t0

    t_sep = []
    disagree = []
    for i, (s, g) in enumerate(pairs[:sample]):
        t0 = time.perf_counter()
        one = nopath.certify(problem.with_endpoints(s, g), config=cfg)
        t_sep.append(time.perf_counter() - t0)
        b = batch[i]
        if (one.verdict, one.culprits) != (b.verdict, b.culprits):
            disagree.append({"query": i, "certify": [one.verdict, one.culprits],
                             "batch": [b.verdict, b.culprits]})  # fmt: skip
    mean_sep = sum(t_sep) / sample
    extrapolated = sample < len(pairs)
    t_sep_total = mean_sep * len(pairs) if extrapolated else sum(t_sep)
    speedup = t_sep_total / t_batch
    st = cache.stats
    row = {
        "scenario": args.scenario,
        "queries": len(pairs),
        "batch_s": t_batch,
        "batch_ms_per_query": 1e3 * t_batch / len(pairs),
        "separate_sample": sample,
        "separate_sample_s": sum(t_sep),
        "separate_ms_per_query": 1e3 * mean_sep,
        "separate_total_s": t_sep_total,
        "separate_total_extrapolated": extrapolated,
        "speedup": speedup,
        "verdicts": dict(Counter(c.verdict for c in batch)),
        "sample_agrees": not disagree,
        "disagreements": disagree,
        "cache": {
            "calls": st.calls,
            "answered_from_cache": st.answered,
            "traced": st.traced,
            "not_kept": st.not_kept,
            "components": st.components,
            "edges": st.edges,
        },
    }
    how = f"extrapolated from {sample}" if extrapolated else "measured"
    print(
        f"{args.scenario}: {len(pairs)} queries, batch {t_batch:.2f} s "
        f"({row['batch_ms_per_query']:.1f} ms/query); separate certify "
        f"{1e3 * mean_sep:.1f} ms/query, {t_sep_total:.1f} s for {len(pairs)} ({how}); "
        f"speed-up {speedup:.1f}x; verdicts {row['verdicts']}; sample agrees: {not disagree}; "
        f"cache: {st.traced} traced, {st.answered} answered from the cache, "
        f"{st.components} components, {st.edges:,} edges"
    )
    path = write_result(
        "batch",
        {
            "benchmark": "batch",
            "unit": "seconds (lower is better); speedup = separate / batch",
            "rows": [row],
            "stamp": stamp(args.threads),
        },
    )
    print(f"wrote {path}")
    return 0 if not disagree else 1


if __name__ == "__main__":
    sys.exit(main())
