# The README's two commands: `make lab` opens the course, `make test` runs every test.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: lab test bench grade-example release lint clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,bench,dev]'
	touch $(STAMP)

# Jupyter refuses to run as root unless told; these course machines and containers are root.
ROOT_FLAG := $(if $(filter 0,$(shell id -u)),--allow-root)

lab: $(STAMP)
	$(VENV)/bin/jupyter lab $(ROOT_FLAG) notebooks/

# make reports any failing recipe as 2; .ci/run reads pytest's own exit code from here.
test: $(STAMP)
	$(PY) -m pytest; status=$$?; echo $$status > $(VENV)/pytest-exit-code; exit $$status

bench: $(STAMP)
	$(PY) -m benchmarks

grade-example: $(STAMP)
	rm -rf examples/graded
	$(VENV)/bin/grader grade examples/submissions --out examples/graded

release: $(STAMP)
	$(VENV)/bin/grader release solutions notebooks

lint: $(STAMP)
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .

clean:
	rm -rf $(VENV) examples/graded
