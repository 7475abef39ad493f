# Two entry points for a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
STAMP := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test

.PHONY: demo test fuzz fuzz-long venv lint bench clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PIP) install --quiet -e .
	touch $(STAMP)

$(TEST_STAMP): $(STAMP)
	$(PIP) install --quiet -e '.[test,video,dask,neuroml,study]'
	touch $(TEST_STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/nwn demo --out demo_out

# One pytest process per core; the tests of one file stay together, in their order.
test: $(TEST_STAMP)
	$(PY) -m pytest -q -n auto --dist loadfile

# Property tests with fresh random examples (the suite itself is derandomized).
fuzz: $(TEST_STAMP)
	HYPOTHESIS_PROFILE=explore $(PY) -m pytest -q tests/test_language_fuzz.py tests/test_engine_differential.py tests/test_analysis.py

# 10,000 mutated documents of the real circuits and overlays, fresh seed (see tests/nwn_fuzz.py), and
# 2,000 mutated run directories and sweep folders through every reader (see tests/nwn_fuzz_runs.py).
fuzz-long: $(TEST_STAMP)
	$(PY) tests/nwn_fuzz.py --documents 10000
	$(PY) tests/nwn_fuzz_runs.py --cases 2000

lint: $(TEST_STAMP)
	$(VENV)/bin/ruff check nwn nwn_dsl simulate analysis tests benchmarks studies

bench: $(STAMP)
	$(VENV)/bin/nwn bench

clean:
	rm -rf $(VENV) demo_out build dist
