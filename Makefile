# The README's commands. `make demo` and `make test` each set up everything first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
CBUILD := build/c
SOURCES := CMakeLists.txt pyproject.toml $(shell find core src bindings -type f -not -name '*.pyc')

.PHONY: install demo test test-c test-py bench clean

install: $(STAMP)

$(BIN)/python:
	./scripts/ensure-system.sh
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip

# Build dependencies go into the venv and the build runs without isolation: repeatable,
# and a rebuild does not download them again.
$(STAMP): $(BIN)/python $(SOURCES)
	$(BIN)/pip install -q "scikit-build-core>=0.10" "nanobind>=2.0"
	$(BIN)/pip install -q --no-build-isolation ".[test,bench]"
	touch $@

demo: install
	mkdir -p out
	$(BIN)/snapff simulate examples/xy_table.toml --plot out/xy_table_simulate.png
	@echo "plot: out/xy_table_simulate.png"

test: install test-c test-py

test-c: $(BIN)/python
	cmake -S . -B $(CBUILD) -DCMAKE_BUILD_TYPE=Release >/dev/null
	cmake --build $(CBUILD) -j 2
	ctest --test-dir $(CBUILD) --output-on-failure

test-py: install
	$(BIN)/python -m pytest -q

# The C benchmark is built for this CPU, as the Python extension is.
bench: install
	cmake -S . -B build/bench -DCMAKE_BUILD_TYPE=Release -DSNAPFF_NATIVE=ON -DSNAPFF_TESTS=OFF >/dev/null
	cmake --build build/bench -j 2 --target bench_loop bench_plan
	./build/bench/bench_loop 1e6
	./build/bench/bench_plan
	$(BIN)/python bench/bench_simulate.py
	$(BIN)/python bench/bench_plan.py
	$(BIN)/python bench/bench_startup.py
	$(BIN)/python bench/bench_frf.py

clean:
	rm -rf build $(VENV) out
