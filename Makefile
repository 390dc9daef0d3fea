# The README's two commands: `make lab` opens the course, `make test` runs every test.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
# One venv, two states: what a learner needs (make lab), then the test, bench and dev
# extras on top (make test). Every install is held to the versions in constraints.txt, the
# lock the course was tested with, so it behaves the same in week 1 and week 14.
LAB_STAMP := $(VENV)/.installed-lab
STAMP     := $(VENV)/.installed
PIP       := $(PY) -m pip install --quiet --constraint constraints.txt

.PHONY: lab test bench grade-example release lint lock clean

$(LAB_STAMP): pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PIP) --upgrade pip
	$(PIP) -e .
	touch $(LAB_STAMP)

$(STAMP): $(LAB_STAMP)
	$(PIP) -e '.[test,bench,dev]'
	touch $(STAMP)

# Jupyter refuses to run as root unless told; these course machines and containers are root.
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root)

# JupyterLab at the repository root, so docs/ (which the notebooks cite) is one click away,
# showing notebooks/ first. .jupyter/ is the project's own Jupyter configuration, read
# before the user's: it turns off the "official Jupyter news" pop-up. LAB_ARGS passes more
# options (`make lab LAB_ARGS=--port=9999`).
LAB_ARGS ?=
lab: $(LAB_STAMP)
	JUPYTER_CONFIG_PATH="$(CURDIR)/.jupyter" $(VENV)/bin/jupyter lab $(ROOT_FLAG) \
		--ServerApp.root_dir="$(CURDIR)" --LabApp.default_url=/lab/tree/notebooks $(LAB_ARGS)

# make reports any failing recipe as 2; .ci/run reads pytest's own exit code from here.
test: $(STAMP)
	$(PY) -m pytest; status=$$?; echo $$status > $(VENV)/pytest-exit-code; exit $$status

bench: $(STAMP)
	$(PY) -m benchmarks

grade-example: $(STAMP)
	rm -rf examples/graded examples/graded-renderer
	$(VENV)/bin/grader grade examples/submissions --out examples/graded
	$(VENV)/bin/grader grade examples/renderer --out examples/graded-renderer

release: $(STAMP)
	$(VENV)/bin/grader release solutions notebooks

lint: $(STAMP)
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .

# Refresh the lock (before a semester, not during one): resolve the newest versions that
# pyproject.toml allows in a scratch venv, write them to constraints.txt, then run
# `make clean test` and commit both if it passes.
LOCK_VENV := $(VENV)-lock
lock:
	rm -rf $(LOCK_VENV)
	$(PYTHON) -m venv $(LOCK_VENV)
	$(LOCK_VENV)/bin/python -m pip install --quiet --upgrade pip
	$(LOCK_VENV)/bin/python -m pip install --quiet -e '.[test,bench,dev]'
	{ echo "# The versions the course was tested with: \`make lock\` rewrites this file."; \
	  echo "# Python $$($(LOCK_VENV)/bin/python -c 'import platform; print(platform.python_version())')," \
	    "$$(date -u +%Y-%m-%d)."; \
	  $(LOCK_VENV)/bin/python -m pip freeze --all --exclude-editable; \
	} > constraints.txt
	rm -rf $(LOCK_VENV)

clean:
	rm -rf $(VENV) examples/graded
