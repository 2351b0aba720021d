# Entry points. Every target builds the workspace first (scripts/setup is quick when nothing changed).
SHELL := /bin/bash

# DDS stays on this machine: shared-memory transport only, and a domain of our own.
# Override from the environment or the command line, e.g. `make test ROS_DOMAIN_ID=7`.
export FASTDDS_BUILTIN_TRANSPORTS ?= SHM
export ROS_DOMAIN_ID ?= 42

IN_ENV := scripts/in-env

.PHONY: setup demo test bench soak golden clean distclean

setup:
	scripts/setup

demo: setup
	$(IN_ENV) python -m terrain_planner.ros.demo

# pytest exits 5 when it collects no test: that counts as a failure here too.
test: setup
	$(IN_ENV) python -m pytest test -q

bench: setup
	$(IN_ENV) python bench/run.py

soak: setup
	$(IN_ENV) python soak/run.py

# Issue 18's refactor guard: replan every case recorded at 9df9e9f (scenarios, routes, the
# reproduction grid and the bench worlds) and list every difference; fails on any.
golden: setup
	$(IN_ENV) python bench/golden.py compare test/data/golden

# Build outputs only; `make distclean` also removes .venv (the next setup reinstalls it).
clean:
	rm -rf build install log .pytest_cache test/.pytest_cache .hypothesis

distclean: clean
	rm -rf .venv
