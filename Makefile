# One-command set-up and jobs. `make demo` and `make test` create the venv on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP_VERSION := 26.3
PACKAGES := walking_common h7_description online_balancer footprint_planner pattern_generator trajectory_manager h7_sim_bridge h7_viewer h7_bringup
STAMP := $(VENV)/.installed
# Nodes talk over DDS on this machine only; every job picks its own ROS_DOMAIN_ID.
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export PYTHONDONTWRITEBYTECODE := 1

.PHONY: venv test demo bench lock colcon clean

venv: $(STAMP)

$(STAMP): requirements/requirements.txt requirements/constraints.txt $(foreach p,$(PACKAGES),$(p)/setup.py)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check pip==$(PIP_VERSION)
	$(PY) -m pip install -q --disable-pip-version-check -r requirements/requirements.txt -c requirements/constraints.txt
	$(PY) -m pip install -q --disable-pip-version-check --no-deps --config-settings editable_mode=compat $(foreach p,$(PACKAGES),-e ./$(p))
	touch $(STAMP)

test: $(STAMP)
	$(PY) -m pytest

demo: $(STAMP)
	$(PY) -m h7_bringup.walking_demo --out out/demo

bench: $(STAMP)
	$(PY) bench/run_all.py --out out/bench

lock: $(STAMP)
	{ echo "# Exact versions of every package in the venv (pip freeze of a working install)."; \
	  echo "# Regenerate: make lock"; \
	  $(PY) -m pip freeze --exclude-editable | grep -v -E '^pip=='; } > requirements/constraints.txt

colcon: $(STAMP)
	$(VENV)/bin/colcon build --base-paths $(PACKAGES) --build-base out/colcon/build --install-base out/colcon/install

clean:
	rm -rf out .pytest_cache
