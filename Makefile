# Two commands do all the set-up on a fresh machine:
#   make demo   - create .venv, install aenav, run the main job (evaluate the committed planner, then train
#                 the same configuration on a quick budget)
#   make test   - create .venv, install aenav with the dev and bench extras, run lint + the test suite
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip

.PHONY: demo demo-paper baseline test lint bench-env bench-ae bench-ddpg bench-side-by-side sota clean

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet torch==2.13.0
	$(PIP) install --quiet -c constraints.txt -e ".[dev,bench]"
	touch $@

BEST ?= sota_runs/navigation/final/route/seed0/agent.pt

demo: $(VENV)/.installed
	$(PY) -m aenav.evaluate --policy $(BEST),shield:$(BEST),straight,shield:straight,astar --suites static,moving --episodes 200 --out outputs/demo/eval
	$(PY) train.py experiment=route_td3_quick

demo-paper: $(VENV)/.installed
	$(PY) train.py experiment=quick

baseline: $(VENV)/.installed
	$(PY) -m aenav.demo

# Two workers (one per core; most tests wait on subprocesses); a file's tests share a worker, so the wheel is built once.
test: $(VENV)/.installed
	$(VENV)/bin/ruff check aenav tests
	$(PY) -m pytest -q -n 2 --dist loadfile

lint: $(VENV)/.installed
	$(VENV)/bin/ruff check aenav tests
	$(VENV)/bin/ruff format --check aenav tests

bench-env: $(VENV)/.installed
	$(PY) -m aenav.bench.env_throughput

bench-ae: $(VENV)/.installed
	$(PY) -m aenav.bench.ae_throughput

bench-ddpg: $(VENV)/.installed
	$(PY) -m aenav.bench.ddpg_updates

bench-side-by-side: $(VENV)/.installed
	$(PY) -m aenav.bench.side_by_side

sota: $(VENV)/.installed
	bash sota_runs/run.sh

clean:
	rm -rf $(VENV) outputs multirun
