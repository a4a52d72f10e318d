# The two commands of the README. Each sets up its own virtual environment on first use:
# the CPU build of torch first (so no dependency can pull a CUDA build), then mute-slam itself, then its C++
# kernels (built once, in parallel, about 1.5 min on 2 cores; without a compiler the PyTorch fallback runs).
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
PYTEST_ARGS ?=

.PHONY: demo test install clean

install: $(STAMP)

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet torch==2.13.0
	$(PY) -m pip install --quiet -e ".[test]"
	$(PY) -m mute_slam.native
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m mute_slam.demo

test: $(STAMP)
	$(PY) -m pytest $(PYTEST_ARGS)

clean:
	rm -rf $(VENV) build *.egg-info
