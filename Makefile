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

.PHONY: venv demo test lint bench clean

venv: $(STAMP)

$(STAMP): requirements.txt requirements-dev.txt constraints.txt $(foreach p,$(PKGS),ros_ws/src/$(p)/setup.py)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade "pip==26.3"
	$(BIN)/python -m pip install --quiet -r requirements-dev.txt -c constraints.txt
	$(BIN)/python -m pip install --quiet --no-deps $(foreach p,$(PKGS),-e ros_ws/src/$(p))
	touch $(STAMP)

# The standard scenario through the whole node graph (one process per node, simulated time):
# startup homing, PID law, recorded to runs/*.mcap, metrics printed.
demo: venv
	$(BIN)/puma run --scenario standard --law pid --homing

test: venv lint
	$(BIN)/python -m pytest tests

lint: venv
	$(BIN)/ruff check ros_ws/src tests
	$(BIN)/mypy

bench: venv
	$(BIN)/python -m pytest tests/bench -p no:cacheprovider --benchmark-enable --benchmark-only --benchmark-columns=median,mean,min,max,rounds

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache
