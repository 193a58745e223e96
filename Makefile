# Quick start: `make run` (default scenario), `make test` (whole suite), `make bench`.
VENV ?= .venv
PY := $(VENV)/bin/python
ND := $(VENV)/bin/nd
PACKAGES := nd_common nd_model nd_sim_bridge nd_trajectory nd_ik nd_control nd_tools
STAMP := $(VENV)/.installed
SCENARIO ?= three_link_neuro

.PHONY: setup run test faults bench bench-compare profile lint fixtures lock clean soak test-stress

$(STAMP): requirements.lock $(foreach p,$(PACKAGES),src/$(p)/setup.py)
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps $(foreach p,$(PACKAGES),-e src/$(p))
	$(PY) -c "from nd_control.nac_kernels import warm_up as nac; from nd_ik.mzn_kernels import warm_up as mzn; from nd_trajectory.dnn_kernels import warm_up as dnn; nac(); mzn(); dnn()"
	@touch $(STAMP)

setup: $(STAMP)

run: setup
	$(ND) run $(SCENARIO)

test: setup
	$(PY) -m pytest

# The full fault matrix (make test runs a representative subset of test/faults).
faults: setup
	ND_FAULT_MATRIX=full $(PY) -m pytest test/faults

bench: setup
	$(PY) bench/run_all.py

# Ratios of the results of the last `make bench` (bench/results/*.json) to the committed ones.
bench-compare: setup
	$(PY) bench/compare.py

# Flame graphs (py-spy, SVG) of every node of a short run: bench/results/profile_<scenario>_<node>.svg
PROFILE_SCENARIO ?= atlas_com
PROFILE_DURATION ?= 3
profile: setup
	$(PY) bench/profile_nodes.py --scenario $(PROFILE_SCENARIO) --duration $(PROFILE_DURATION)

# Long runs (not part of `make test`): memory, lost messages and tick times over SOAK_MINUTES per run.
SOAK_MINUTES ?= 30
soak: setup
	$(PY) bench/soak.py --minutes $(SOAK_MINUTES)

# The ROS tests STRESS_ROUNDS times in a row beside two CPU burners (timeouts scale with the load).
STRESS_ROUNDS ?= 20
test-stress: setup
	$(PY) bench/stress_tests.py --rounds $(STRESS_ROUNDS)

# ruff, and mypy --strict on the ROS-free modules (pyproject.toml [tool.mypy]; test/test_types.py checks the same).
lint: setup
	$(VENV)/bin/ruff check src test bench
	$(PY) -m mypy

# Regenerate the small MCAP fixtures the replay tests use.
fixtures: setup
	$(PY) -m nd_tools.fixtures test/data

# Re-resolve requirements.in into the pinned requirements.lock (needs the package index).
lock:
	rm -rf .lockvenv && python3 -m venv .lockvenv
	.lockvenv/bin/pip install --quiet --dry-run --ignore-installed --report .lockvenv/report.json -r requirements.in
	.lockvenv/bin/python -c "import json; r = json.load(open('.lockvenv/report.json')); \
	  pins = [f'{n}=={v}' for n, v in sorted((i['metadata']['name'], i['metadata']['version']) for i in r['install'])]; \
	  open('requirements.lock', 'w').write('# Generated from requirements.in by make lock: every distribution the project installs, pinned.\n' + '\n'.join(pins) + '\n')"
	rm -rf .lockvenv

clean:
	rm -rf $(VENV) build install log .pytest_cache
