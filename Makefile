# quatspec: `make` sets up, regenerates, builds, checks every target and prints the
# conformance table; `make test` runs the test suite.
PY       ?= .venv/bin/python
CC       ?= cc
CSTD     := -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Wconversion \
            -Wcast-qual -Wstrict-prototypes -Werror
CFLAGS   ?= -O2
BUILD    := build/c
CSRC     := generated/c/quatspec.c
CHDR     := generated/c/quatspec.h
BSRC     := generated/c/quatspec_batch.c
BHDR     := generated/c/quatspec_batch.h
export PYTHONHASHSEED := 0

.PHONY: all setup generate check-generated build check vectors test bench clean

all: setup generate build check

setup: .venv/.setup-done

.venv/.setup-done: pyproject.toml tools/setup.sh
	bash tools/setup.sh
	touch $@

generate: setup
	$(PY) -m generator

check-generated: setup
	$(PY) -m generator --check --quiet

build: $(BUILD)/libquatspec.a $(BUILD)/libquatspec.so

$(BUILD)/quatspec.o: $(CSRC) $(CHDR)
	@mkdir -p $(BUILD)
	$(CC) $(CSTD) $(CFLAGS) -fPIC -c $(CSRC) -o $@

$(BUILD)/quatspec_batch.o: $(BSRC) $(BHDR) $(CHDR)
	@mkdir -p $(BUILD)
	$(CC) $(CSTD) $(CFLAGS) -fPIC -c $(BSRC) -o $@

# the batch kernels ride along: the NumPy package uses libquatspec.so when it finds it
$(BUILD)/libquatspec.a: $(BUILD)/quatspec.o $(BUILD)/quatspec_batch.o
	ar rcs $@ $^

$(BUILD)/libquatspec.so: $(BUILD)/quatspec.o $(BUILD)/quatspec_batch.o
	$(CC) -shared -o $@ $^ -lm

vectors: setup
	$(PY) -m conformance.vectors

check: setup build
	$(PY) -m conformance.report

# pytest exits 5 when it collected no test; that is a failure, not a pass
test: setup
	@$(PY) -m pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "make test: no tests collected" >&2; exit 1; fi; exit $$rc

bench: setup build
	$(PY) -m bench

clean:
	rm -rf build
