# Two commands on a fresh machine: `make demo` and `make test` (both create .venv when missing).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
PKGS := puma_msgs_py puma_description puma_runtime puma_bag puma_sim puma_dsp puma_upper puma_analysis puma_bringup puma_tools
STAMP := $(VENV)/.installed
# Every process of the test suite gets its own DDS domain (tests/conftest.py); these keep
# anything started from make on this machine only.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export AMENT_PREFIX_PATH := $(abspath $(VENV))
export MPLBACKEND := Agg

.PHONY: venv bytecode demo test lint bench soak clean

venv: $(STAMP)

# The workspace's bytecode, as pip writes it for installed wheels: every node process and
# command imports it instead of compiling the sources again (PYTHONDONTWRITEBYTECODE, set on
# some hosts, stops Python from caching it on its own). Only changed sources are compiled.
bytecode: venv
	$(BIN)/python -m compileall -q ros_ws/src

$(STAMP): requirements.txt requirements-dev.txt constraints.txt $(foreach p,$(PKGS),ros_ws/src/$(p)/setup.py)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3"
	$(BIN)/python -m pip install --quiet -r requirements-dev.txt -c constraints.txt
	$(BIN)/python -m pip install --quiet --no-deps $(foreach p,$(PKGS),-e ros_ws/src/$(p))
	touch $(STAMP)

# The standard scenario through the whole node graph (one process per node, simulated time):
# startup homing, PID law, recorded to runs/*.mcap, metrics printed.
demo: bytecode
	$(BIN)/puma run --scenario standard --law pid --homing

test: bytecode lint
	$(BIN)/python -m pytest tests examples

lint: venv
	$(BIN)/ruff check ros_ws/src tests examples
	$(BIN)/mypy

# The benchmarks of tests/bench (all but the soak; their figures to .bench/results.json), then
# docs/performance.md from them. The page is written even when a benchmark fails (it lists what
# ran), and make still fails. `make soak`: the 10-minute wall-clock soak, then the page again.
BENCH_RUN := $(BIN)/python -m pytest -p no:cacheprovider --benchmark-enable --benchmark-only --benchmark-columns=median,mean,min,max,rounds
BENCH_PAGE := $(BIN)/python tests/bench/write_performance.py --results .bench/results.json --soak .bench/soak.json --out docs/performance.md

bench: bytecode
	mkdir -p .bench && rm -f .bench/results.json
	$(BENCH_RUN) tests/bench --ignore=tests/bench/test_bench_soak.py --benchmark-json=.bench/results.json; \
	  status=$$?; $(BENCH_PAGE) && exit $$status

soak: bytecode
	mkdir -p .bench && rm -f .bench/soak.json
	$(BENCH_RUN) tests/bench/test_bench_soak.py --benchmark-json=.bench/soak.json; \
	  status=$$?; $(BENCH_PAGE) && exit $$status

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
