# vigil — every target does its own set-up on a fresh Debian machine (venv, pip
# packages, and the Mesa/EGL libraries the off-screen renderer needs).
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.setup-stamp
OUT ?= out
# pytest-xdist workers of `make test` (one per core of the 2-core CI machine)
TEST_WORKERS ?= 2
EGL_PKGS := libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 libgles2 libgl1 mesa-vulkan-drivers

.PHONY: setup test lint demo bench-speed browser clean

$(STAMP): pyproject.toml
	@missing=""; for p in $(EGL_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	    echo "installing Debian packages for off-screen rendering:$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	  else echo "please install:$$missing (needed for off-screen rendering)"; fi; \
	fi
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[dev]"
	$(BIN)/python -m pip install -q --no-deps trackeval==1.3.0
	touch $(STAMP)

setup: $(STAMP)

lint: $(STAMP)
	$(BIN)/ruff check .

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -n $(TEST_WORKERS) --dist loadfile

demo: $(STAMP)
	$(BIN)/vigil demo --out $(OUT)/demo

# Optional: Debian's chromium for the report's browser check (tests/bench/report/test_report.py
# skips without it). Not part of setup: 25 packages, 103 MB download, 398 MB installed.
browser:
	@if command -v chromium >/dev/null; then echo "chromium: $$(command -v chromium)"; \
	elif [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null; then \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends chromium; \
	else echo "please install chromium (apt-get install --no-install-recommends chromium)"; fi

bench-speed: $(STAMP)
	$(BIN)/python bench/speed.py --out $(OUT)/speed.json $(SPEED_ARGS)

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache .ruff_cache *.egg-info
