# Two commands set everything up on a fresh machine:
#   make demo   - install into .venv and run the robot on the default world (pictures in out/demo)
#   make test   - install into .venv (with test tools) and run the whole test suite
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test install system-deps clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

install: $(BIN)/python system-deps
	$(BIN)/python -m pip install -q -e ".[test]"

# graphviz renders tree pictures (svg/png); text and dot dumps work without it.
system-deps:
	@if ! command -v dot >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing graphviz"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz >/dev/null) \
	      || echo "graphviz not installed: tree pictures fall back to dot and text"; \
	  else echo "graphviz not found: tree pictures fall back to dot and text"; fi; \
	fi

demo: install
	$(BIN)/mazebt run --out out/demo

test: install
	$(BIN)/python -m pytest -n 2 tests

clean:
	rm -rf $(VENV) out
