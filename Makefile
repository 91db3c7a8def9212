# make setup  - create .venv and install the pinned stack (idempotent, fast when present)
# make demo   - set-up, then the main job at its default scale, ending with the agent's scripted demo
# make test   - set-up, then the whole test suite (two workers: pytest-xdist, a file per worker)
PYTHON_BOOT ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.setup-stamp
export MUJOCO_GL ?= egl
export PYOPENGL_PLATFORM ?= egl
export HF_HUB_OFFLINE := 1
export TRANSFORMERS_OFFLINE := 1
export HF_DATASETS_OFFLINE := 1
export TOKENIZERS_PARALLELISM := false

.PHONY: setup demo test lint bench clean

setup: $(STAMP)

$(STAMP): requirements.txt requirements-nodeps.txt pyproject.toml scripts/setup_system.sh
	bash scripts/setup_system.sh
	@$(PYTHON_BOOT) -c 'import sys; assert sys.version_info[:2] == (3, 11), f"Python 3.11 is required, found {sys.version.split()[0]}"'
	test -x $(PY) || $(PYTHON_BOOT) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade "pip>=24"
	$(PY) -m pip install -q -r requirements.txt
	$(PY) -m pip install -q --no-deps -r requirements-nodeps.txt
	$(PY) -m pip install -q --no-deps --no-build-isolation -e .
	touch $(STAMP)

demo: setup
	$(VENV)/bin/beast-pipeline
	$(VENV)/bin/beast demo --out artifacts/demo

test: setup
	$(PY) -m pytest -q -n 2 --dist loadfile tests

lint: setup
	$(VENV)/bin/ruff check sim augment train eval runtime tests benchmarks
	$(VENV)/bin/ruff format --check sim augment train eval runtime tests benchmarks

bench: setup
	$(PY) benchmarks/bench_augment.py
	$(PY) benchmarks/audit_labels.py

clean:
	rm -rf artifacts
