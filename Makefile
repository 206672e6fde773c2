# The two set-up commands of the README are `make run` and `make test`; each installs first.
PY ?= python3
PIP_INSTALL = $(PY) -m pip install -q --disable-pip-version-check

.PHONY: install install-dev run test test-all bench report lint

install:
	$(PIP_INSTALL) -e .

install-dev:
	$(PIP_INSTALL) -e ".[dev]"

run: install
	$(PY) -m multilift.run

test: install-dev
	$(PY) -m pytest -q

test-all: install-dev
	$(PY) -m pytest -q -m ""

bench: install
	$(PY) -m multilift.bench
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 XLA_FLAGS=--xla_cpu_multi_thread_eigen=false \
		taskset -c 0 $(PY) -m multilift.export.compute

report: install
	PY=$(PY) bash experiments/report.sh

lint: install-dev
	$(PY) -m ruff check multilift tests
