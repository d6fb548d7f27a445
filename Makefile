# SPDX-FileCopyrightText: 2026 ftde developers
# SPDX-License-Identifier: Apache-2.0
# The two commands of the README: `make demo` and `make test`. Each creates .venv/ from the
# machine's python3 and installs everything first; the install step re-runs only when
# requirements.txt or a package's setup files change.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.ftde-installed
PACKAGES := ftde_msgs_py ftde_control ftde_sim
SETUP_FILES := $(foreach p,$(PACKAGES),$(p)/setup.py $(p)/setup.cfg $(p)/package.xml)
# control_msgs (FollowJointTrajectory), which no ROS wheel of the registry has: colcon-built
# from third_party/control_msgs into .venv/opt/ (about a minute), again only when its
# definitions, its build script or requirements.txt change, or the venv is new
CONTROL_MSGS_STAMP := $(VENV)/.control-msgs-built
CONTROL_MSGS_INPUTS := third_party/build_control_msgs.py \
	third_party/control_msgs/COLCON_IGNORE \
	$(wildcard third_party/control_msgs/*.txt third_party/control_msgs/*.xml \
	  third_party/control_msgs/msg/*.msg third_party/control_msgs/action/*.action)
OUT ?= out

.PHONY: venv demo test test-under-load lint reproduce bench clean sample-bag

venv: $(STAMP) $(CONTROL_MSGS_STAMP)

$(STAMP): requirements.txt $(SETUP_FILES)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation \
		$(foreach p,$(PACKAGES),-e ./$(p))
	@# setup.cfg installs executables to lib/<pkg>/ (where `ros2 run` looks); link them onto PATH too
	for p in $(PACKAGES); do for f in $(VENV)/lib/$$p/*; do [ -f "$$f" ] && ln -sf "../lib/$$p/$$(basename $$f)" $(VENV)/bin/; done; done; true
	touch $(STAMP)

# after the venv (order only: a change of the ftde packages' setup files does not rebuild it)
$(CONTROL_MSGS_STAMP): requirements.txt $(CONTROL_MSGS_INPUTS) | $(STAMP)
	$(PY) third_party/build_control_msgs.py
	touch $(CONTROL_MSGS_STAMP)

# The main job: arm_sim, controller and recorder as three ROS 2 processes, then metrics from the bag.
demo: $(STAMP)
	$(VENV)/bin/ftde demo --out $(OUT)/demo

reproduce: $(STAMP)
	$(VENV)/bin/ftde reproduce --out $(OUT)/reproduce

# the suite's files on TEST_WORKERS processes (pytest-xdist): a file's tests stay together (its
# module fixtures are built once), and each test claims its own ROS domain. Most of the suite
# waits on DDS and on nodes it started, so 4 workers keep a 2-core machine busy; TEST_WORKERS=0
# runs it in this one process
TEST_WORKERS ?= 4
test: $(STAMP) $(CONTROL_MSGS_STAMP)
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile

# `make test` three times in a row on a busy machine: two CPU-bound processes and a second ROS
# system (`ftde demo` in a loop, in its own folder; it claims its ROS domain as the tests do,
# ftde_msgs_py/domains.py) run beside it; all of them are stopped at the end (trap), also on
# Ctrl-C. Fails if any of the three runs fails (the demos' own failures are kept in
# $(OUT)/load-demo-failed-N for a look, and do not fail it). Takes about an hour.
test-under-load: $(STAMP)
	@mkdir -p $(OUT); \
	python3 -c 'while True: pass' & hog1=$$!; \
	python3 -c 'while True: pass' & hog2=$$!; \
	( trap 'kill -TERM $$demo 2>/dev/null; wait $$demo; exit 0' TERM; \
	  demos=0; \
	  while :; do \
	    demos=$$((demos + 1)); \
	    $(VENV)/bin/ftde demo --out $(OUT)/load-demo \
	      >>$(OUT)/load-demo.log 2>&1 & demo=$$!; \
	    if ! wait $$demo; then \
	      rm -rf $(OUT)/load-demo-failed-$$demos; \
	      cp -r $(OUT)/load-demo $(OUT)/load-demo-failed-$$demos 2>/dev/null; \
	      echo "== demo $$demos failed: its folder is $(OUT)/load-demo-failed-$$demos" \
	        >>$(OUT)/load-demo.log; \
	    fi; \
	  done ) & loop=$$!; \
	trap 'kill $$hog1 $$hog2 2>/dev/null; kill -TERM $$loop 2>/dev/null; wait $$loop' EXIT; \
	trap 'exit 130' INT; trap 'exit 143' TERM; \
	failed=''; \
	for run in 1 2 3; do \
	  echo "== make test, run $$run of 3, beside 2 CPU hogs and a loop of ftde demo"; \
	  $(MAKE) --no-print-directory test || failed="$$failed $$run"; \
	done; \
	if [ -n "$$failed" ]; then echo "test-under-load: run(s)$$failed failed"; exit 1; fi; \
	echo 'test-under-load: all 3 runs passed'

# ruff (pyflakes, pycodestyle at 100 columns, isort, pydocstyle; see ruff.toml) and mypy
# (strict on ftde_control.core and ftde_control.models; see mypy.ini)
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/mypy

# every speed figure side by side in one run (docs/benchmarks.md): a table with each goal met or
# missed, and the figures in $(OUT)/bench.json. About 4 minutes; benchmarks/*.py add others
bench: $(STAMP)
	$(VENV)/bin/ftde bench --json $(OUT)/bench.json

clean:
	rm -rf $(VENV) $(OUT) build install log

# Regenerates bags/paper_pybullet_1s (the sample bag tests and docs use): 1 s of the demo,
# rewritten under its own name. Deterministic (lockstep), so the bag's content does not change.
sample-bag: $(STAMP)
	rm -rf $(OUT)/sample bags/paper_pybullet_1s
	$(VENV)/bin/ftde demo --out $(OUT)/sample --duration 1
	$(VENV)/bin/ftde bag recover $(OUT)/sample/bag --out bags/paper_pybullet_1s
	cp $(OUT)/sample/params.yaml bags/paper_pybullet_1s.params.yaml
