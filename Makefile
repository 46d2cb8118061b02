# AGAS: two commands do everything on a fresh machine (Python 3.12 + the registries only):
#   make demo   set up, build, and fly the default guided drop through the node graph
#   make test   set up, build, and run the test suite
# Set-up steps skip themselves when already done (stamps below).

SHELL := /bin/bash
.DEFAULT_GOAL := help

VENV        := .venv
STAMP_VENV  := $(VENV)/.agas-installed
STAMP_BUILD := ros_ws/install/.agas-built
WITH_ENV    := ros_ws/scripts/with_env.sh
PYTEST_ARGS ?=
DEMO_OUT    ?= out/demo

# Everything colcon has to (re)install: package manifests, interfaces, installed data files.
# Python sources are symlink-installed and need no rebuild (a new package, i.e. a new
# __init__.py, does).
BUILD_INPUTS := $(shell find agas_sim agas_guidance sas_optimizer ros_ws/src/agas_interfaces \
	ros_ws/src/agas_common ros_ws/src/agas_tools ros_ws/src/agas_bringup \
	\( -name package.xml -o -name setup.py -o -name setup.cfg -o -name CMakeLists.txt \
	   -o -name '*.msg' -o -name '*.srv' -o -path '*/resource/*' -o -path '*/config/*' \
	   -o -name __init__.py \
	   -o -path '*/launch/*' \) -type f 2>/dev/null)

.PHONY: help setup build test demo bench lint lock clean pure-check

help:
	@echo "make demo    set up, build, fly the default drop (plot in $(DEMO_OUT)/)"
	@echo "make test    set up, build, run the tests"
	@echo "make bench   performance figures (bench/)"
	@echo "make lint    ruff"
	@echo "make pure-check  pip-install the pure packages in a plain venv (no ROS), run agas montecarlo/sas"
	@echo "make lock    regenerate requirements.lock from requirements.in"
	@echo "make clean   remove build output (keeps .venv)"

$(STAMP_VENV): requirements.lock ros_ws/scripts/bootstrap_venv.sh
	ros_ws/scripts/bootstrap_venv.sh

setup: $(STAMP_VENV)

$(STAMP_BUILD): $(STAMP_VENV) $(BUILD_INPUTS) ros_ws/scripts/build.sh
	ros_ws/scripts/build.sh

build: $(STAMP_BUILD)

test: $(STAMP_BUILD)
	$(WITH_ENV) python -m pytest $(PYTEST_ARGS)

demo: $(STAMP_BUILD)
	$(WITH_ENV) agas drop --out $(DEMO_OUT) --plot $(DEMO_OUT)/drop.png

bench: $(STAMP_BUILD)
	for b in bench/bench_*.py; do echo "== $$b"; $(WITH_ENV) python $$b || exit 1; done

pure-check:
	bench/pure_install.sh

lint: $(STAMP_VENV)
	$(VENV)/bin/ruff check .

lock:
	ros_ws/scripts/lock.sh

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log
