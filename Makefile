# hip-mehl: two commands do everything on a fresh machine (Debian, Python 3.11-3.13, cmake, g++).
#   make demo   set up what is missing, then replay the default bag through the node (default grid)
#   make test   set up what is missing, then run the tests
# Setup is idempotent: stamps inside .venv record what was done (remove .venv to start over).

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMPS := $(VENV)/.hip-mehl
MSGS := $(wildcard msg_defs/hip_mehl_msgs/msg/*.msg) msg_defs/hip_mehl_msgs/CMakeLists.txt msg_defs/hip_mehl_msgs/package.xml

# DDS discovery stays on this host, in every process make starts
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export ROS_LOG_DIR ?= $(CURDIR)/build/ros-log

.PHONY: setup demo test lint bench clean
setup: $(STAMPS)/msgs

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMPS)/deps: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e '.[dev,msgs]'
	mkdir -p $(STAMPS) && touch $@

$(STAMPS)/msgs: $(STAMPS)/deps $(MSGS) scripts/build_msgs.sh
	scripts/build_msgs.sh $(CURDIR)/$(VENV)
	touch $@

demo: setup
	mkdir -p $(ROS_LOG_DIR)
	$(BIN)/hip-mehl replay bags/subject01-1cycle

test: setup
	mkdir -p $(ROS_LOG_DIR)
	$(BIN)/python -m pytest -q

lint: setup
	$(BIN)/ruff check solver hip_mehl_ros tests bench studies
	$(BIN)/mypy

bench: setup
	$(BIN)/python -m bench.solver

clean:
	rm -rf $(VENV) build results
