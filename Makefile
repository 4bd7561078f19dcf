# Developer shortcuts. The README's two quick-start commands need none of this.
PY ?= python

.PHONY: install check format test test-all bench

install:            ## editable install with every extra
	$(PY) -m pip install -e ".[test,plan,svm,plot,mesh,view]"

check:              ## lint and format check (what CI would complain about)
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .

format:
	$(PY) -m ruff format .
	$(PY) -m ruff check --fix .

test:               ## the default suite (slow tests excluded)
	$(PY) -m pytest

test-all:           ## every test, slow ones included
	$(PY) -m pytest -m "slow or not slow"

bench:              ## micro-benchmarks and the Table I harness (results in benchmarks/results/)
	$(PY) benchmarks/sdf_throughput.py
	$(PY) benchmarks/trace_throughput.py --threads 2
	$(PY) benchmarks/table1.py --trials 3 --threads 2
