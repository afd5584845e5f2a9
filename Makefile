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
# the standalone C conformance runner (conformance/c_runner) and its generated dispatch table
RUNNER   := $(BUILD)/qs_conformance
RSRC     := conformance/c_runner/runner.c generated/c/quatspec_dispatch.c
RHDR     := generated/c/quatspec_dispatch.h $(CHDR)
SANITIZE := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all
export PYTHONHASHSEED := 0

.PHONY: lint all setup generate check-generated build c-runner c-runner-sanitize c-matrix eigen-adapter conformance-report check vectors test bench clean fuzz fuzz-short

all: setup generate build check

setup: .venv/.setup-done

.venv/.setup-done: pyproject.toml tools/setup.sh
	bash tools/setup.sh
	touch $@

generate: setup
	$(PY) -m generator

check-generated: setup
	$(PY) -m generator --check --quiet

# the C targets' libraries and conformance runners: rules generated from each target's
# description (generator/targets/<name>/), see generated/targets.mk
include generated/targets.mk

build: $(TARGET_LIBRARIES) $(TARGET_RUNNERS)

c-runner: $(RUNNER)

# the runner and the library together under AddressSanitizer + UBSan (make test runs it);
# SAN_CC picks the compiler (gcc or clang)
SAN_CC ?= $(CC)
c-runner-sanitize: $(BUILD)/sanitize-$(notdir $(SAN_CC))/qs_conformance

$(BUILD)/sanitize-%/qs_conformance: $(RSRC) $(RHDR) $(CSRC)
	@mkdir -p $(dir $@)
	$* $(CSTD) $(SANITIZE) -Igenerated/c $(RSRC) $(CSRC) -lm -o $@

# The C build matrix: gcc and clang, -O2 and -O3 -march=native, -ffp-contract=fast and off,
# each the standalone C runner over every vector with every case passing (quatspec.h,
# "Compiler flags").  Only quatspec.c is compiled per cell; the runner and its dispatch
# table once per compiler.  A cell's stamp (build/matrix/<cell>/passed) is rebuilt only
# when the C or the vectors change; `make test` runs it with -j2.
MATRIX_CCS := gcc clang
MATRIX_OPTS := O2 O3native
MATRIX_CONTRACTS := fast off
MATRIX := build/matrix
VECTOR_MIRRORS := $(wildcard conformance/vectors/*.txt)
matrix_opt = $(if $(filter O3native,$(1)),-O3 -march=native,-O2)
MATRIX_CELLS := $(foreach c,$(MATRIX_CCS),$(foreach o,$(MATRIX_OPTS),$(foreach f,$(MATRIX_CONTRACTS),$(c)-$(o)-$(f))))

define matrix_compiler
$(MATRIX)/$(1)-runner/runner.o: conformance/c_runner/runner.c $(RHDR)
	@mkdir -p $$(dir $$@)
	$(1) $(CSTD) -O2 -Igenerated/c -c $$< -o $$@

$(MATRIX)/$(1)-runner/quatspec_dispatch.o: generated/c/quatspec_dispatch.c $(RHDR)
	@mkdir -p $$(dir $$@)
	$(1) $(CSTD) -O2 -Igenerated/c -c $$< -o $$@
endef

# $(1) compiler, $(2) optimization (O2, O3native), $(3) contraction (fast, off)
define matrix_cell
$(MATRIX)/$(1)-$(2)-$(3)/quatspec.o: $(CSRC) $(CHDR)
	@mkdir -p $$(dir $$@)
	$(1) $(CSTD) $(call matrix_opt,$(2)) -ffp-contract=$(3) -c $$< -o $$@

$(MATRIX)/$(1)-$(2)-$(3)/qs_conformance: $(MATRIX)/$(1)-$(2)-$(3)/quatspec.o $(MATRIX)/$(1)-runner/runner.o $(MATRIX)/$(1)-runner/quatspec_dispatch.o
	$(1) $$^ -lm -o $$@

$(MATRIX)/$(1)-$(2)-$(3)/passed: $(MATRIX)/$(1)-$(2)-$(3)/qs_conformance $(VECTOR_MIRRORS)
	@if $$< --dir conformance/vectors > $$(@D)/report.txt; then \
	    echo "c-matrix $(1) $(call matrix_opt,$(2)) -ffp-contract=$(3): $$$$(tail -n 1 $$(@D)/report.txt)"; touch $$@; \
	else cat $$(@D)/report.txt; echo "c-matrix $(1) $(call matrix_opt,$(2)) -ffp-contract=$(3): FAILED" >&2; exit 1; fi
endef

$(foreach c,$(MATRIX_CCS),$(eval $(call matrix_compiler,$(c))))
$(foreach c,$(MATRIX_CCS),$(foreach o,$(MATRIX_OPTS),$(foreach f,$(MATRIX_CONTRACTS),$(eval $(call matrix_cell,$(c),$(o),$(f))))))

c-matrix: $(foreach cell,$(MATRIX_CELLS),$(MATRIX)/$(cell)/passed)

# Eigen 3.4 behind the verify protocol (Debian libeigen3-dev); verify also builds it on demand
CXX ?= g++
eigen-adapter: build/eigen_adapter

build/eigen_adapter: conformance/eigen_adapter/eigen_adapter.cpp
	@mkdir -p build
	$(CXX) -std=c++17 -O2 -Wall -Wextra -I/usr/include/eigen3 $< -o $@

# how the shipped adapters (rowan, scipy, numpy-quaternion, pyquaternion, transforms3d,
# pytransform3d, jaxlie, Eigen) fare against the vectors (committed)
conformance-report: setup eigen-adapter
	$(PY) -m conformance.verify --report docs/conformance-report.md

vectors: setup
	$(PY) -m conformance.vectors

check: setup build
	$(PY) -m conformance.report

# ruff (lint + format) and mypy over the hand-written Python
LINTED := spec generator conformance tools tests bench fuzz examples docs
lint: setup
	$(PY) -m ruff check $(LINTED)
	$(PY) -m ruff format --check $(LINTED)
	$(PY) -m mypy spec generator conformance tools tests bench fuzz

# make test: lint, the C build matrix, pytest (exit 5 = no test collected: a failure, not
# a pass), the short fuzz run; and the work tree as it was (git status before = after)
GIT_STATUS := git status --porcelain --untracked-files=all
test: setup lint build
	@if git rev-parse --git-dir >/dev/null 2>&1; then $(GIT_STATUS) > build/git-status-before; fi
	$(MAKE) --no-print-directory -j2 c-matrix
	@$(PY) -m pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "make test: no tests collected" >&2; exit 1; fi; exit $$rc
	$(MAKE) --no-print-directory fuzz-short
	@if [ -f build/git-status-before ]; then $(GIT_STATUS) | diff -u build/git-status-before - \
	    || { echo "make test: the work tree changed (git status above)" >&2; exit 1; }; fi

bench: setup build
	$(PY) -m bench

clean:
	rm -rf build

# Fuzzing (issue 6): a libFuzzer target over every generated C function under ASan+UBSan
# (invariants: no crash, no sanitizer report, finite outputs on each op's domain), then a
# bounded differential run of C against NumPy.  FUZZ_SECONDS bounds each half.
FUZZ_SECONDS ?= 30
FUZZ_BIN := build/fuzz/harness

$(FUZZ_BIN): $(CSRC) $(CHDR) fuzz/make_harness.py
	@mkdir -p build/fuzz
	@command -v clang >/dev/null || { echo "fuzz: needs clang with libFuzzer (apt-get install clang libclang-rt-14-dev)"; exit 1; }
	PYTHONPATH=.:generated/python $(PY) fuzz/make_harness.py build/fuzz/harness.c
	clang -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -Igenerated/c \
	    build/fuzz/harness.c $(CSRC) -o $@ -lm

# New corpus units go to build/fuzz/corpus (the first directory), crash files to
# build/fuzz/: the tracked seed corpus fuzz/corpus is only read, so git status stays clean.
FUZZ_FLAGS := -max_len=257 -artifact_prefix=build/fuzz/

fuzz: $(FUZZ_BIN) build
	mkdir -p build/fuzz/corpus
	$(FUZZ_BIN) -max_total_time=$(FUZZ_SECONDS) $(FUZZ_FLAGS) build/fuzz/corpus fuzz/corpus
	PYTHONPATH=.:generated/python $(PY) -m fuzz.differential --seconds $(FUZZ_SECONDS)

fuzz-short: $(FUZZ_BIN) build
	mkdir -p build/fuzz/corpus
	$(FUZZ_BIN) -runs=20000 $(FUZZ_FLAGS) build/fuzz/corpus fuzz/corpus
	PYTHONPATH=.:generated/python $(PY) -m fuzz.differential --seconds 5
