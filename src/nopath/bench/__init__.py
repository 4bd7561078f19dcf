"""The paper's Table I benchmark: our certificates beside the paper's figures and three
baselines, measured in one process (the ``nopath bench`` command prints it)."""

from nopath.bench.table1 import BenchConfig, run_bench, stamp

__all__ = ["BenchConfig", "run_bench", "stamp"]
