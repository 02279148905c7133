# rotorcm — two commands do everything: `make demo` and `make test`.
# Each creates and fills .venv (ROS 2 Jazzy wheels, Python deps, the msg
# package build, the project) when it is missing or out of date; a second run
# with nothing changed is a no-op.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip --disable-pip-version-check
STAMP := $(VENV)/.stamps
MSG_SRC := $(wildcard msgs_schema/msg/*.msg msgs_schema/srv/*.srv) msgs_schema/CMakeLists.txt msgs_schema/package.xml
MSG_BUILD := build/msgs_schema
# Variables the test run and the demo need; set here so nobody exports them by hand.
RUN_ENV := ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST PYTHONDONTWRITEBYTECODE=1
TEST_ENV := $(RUN_ENV) ROS_PYTHON_CHECK_FIELDS=1
PYTEST_ARGS ?=

.PHONY: all env demo test check lint bench bags clean distclean

all: env

env: $(STAMP)/project

$(STAMP)/venv:
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@mkdir -p $(STAMP) && touch $@

$(STAMP)/deps: requirements.txt $(STAMP)/venv
	@echo "[setup] installing pinned dependencies into $(VENV) (ROS 2 Jazzy wheels, numpy, numba, ...)"
	@set -o pipefail; $(PIP) install -q --upgrade "pip>=24" 2>&1 | { grep -v "is ignored: it is neither" || true; }
	@set -o pipefail; $(PIP) install -q -r requirements.txt 2>&1 | { grep -v "is ignored: it is neither" || true; }
	@touch $@

$(STAMP)/msgs: $(MSG_SRC) $(STAMP)/deps
	@echo "[setup] building msgs_schema (rotorcm_msgs) with rosidl into the venv prefix"
	@rm -rf $(MSG_BUILD) && mkdir -p $(MSG_BUILD)
	@V=$$(cd $(VENV) && pwd); \
	  cd $(MSG_BUILD) && AMENT_PREFIX_PATH=$$V CMAKE_PREFIX_PATH=$$V PATH=$$V/bin:$$PATH \
	  cmake ../../msgs_schema -DCMAKE_PREFIX_PATH=$$V -DCMAKE_INSTALL_PREFIX=$$V \
	    -DPython3_EXECUTABLE=$$V/bin/python -DBUILD_TESTING=OFF > cmake.log 2>&1 \
	  && AMENT_PREFIX_PATH=$$V PATH=$$V/bin:$$PATH make -j2 > make.log 2>&1 \
	  && make install > install.log 2>&1 \
	  || { echo "msgs_schema build failed; see $(MSG_BUILD)/*.log"; tail -30 *.log; exit 1; }
	@touch $@

$(STAMP)/project: pyproject.toml $(STAMP)/msgs
	@echo "[setup] installing the rotorcm project (editable)"
	@$(PIP) install -q --no-deps --no-build-isolation -e . > $(STAMP)/project.log 2>&1 || { cat $(STAMP)/project.log; exit 1; }
	@$(PY) -c "import rclpy, rotorcm_msgs.msg, rotorcm" || { echo "environment check failed"; exit 1; }
	@touch $@

demo: env
	@$(RUN_ENV) $(PY) -m rotorcm.apps.warmup
	@$(RUN_ENV) $(VENV)/bin/rotorcm demo

test: env
	@$(TEST_ENV) $(PY) -m rotorcm.apps.warmup
	@$(TEST_ENV) $(PY) -m pytest $(PYTEST_ARGS)

lint: env
	$(VENV)/bin/ruff check .

# Static gates, run by .ci/run before `make test`: lint, types (config in pyproject.toml) and
# one pass of the kernel-versus-twin tests with numba's JIT off (the Python source of every
# marked kernel runs against its NumPy twin). The docstring examples run inside `make test`
# (tests/test_doctests.py).
check: env
	@echo "[check] ruff" && $(VENV)/bin/ruff check .
	@echo "[check] mypy" && $(VENV)/bin/mypy
	@echo "[check] kernel-vs-twin tests with NUMBA_DISABLE_JIT=1" && \
	  $(TEST_ENV) NUMBA_DISABLE_JIT=1 $(PY) -m pytest -q -m twin -p no:cacheprovider tests

bench: env
	@for b in bench/*.py; do echo "== $$b"; $(RUN_ENV) $(PY) $$b || exit 1; done

bags: env
	@$(RUN_ENV) $(PY) -m rotorcm.apps.warmup
	@$(RUN_ENV) $(VENV)/bin/rotorcm bags --out bags

clean:
	rm -rf build .pytest_cache

distclean: clean
	rm -rf $(VENV)
