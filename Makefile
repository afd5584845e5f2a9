# quatspec: `make` sets up, regenerates what spec/ or generator/ changed, builds, checks
# every target (again only when code or vectors changed), one line per step, and prints a
# summary of the conformance check (the full table in build/conformance.txt);
# `make test` runs the test suite; `make help` lists every target.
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

.PHONY: help lint all setup generate check-generated build c-runner c-runner-sanitize c-matrix eigen-adapter conformance-report check vectors vectors-check vectors-text test bench clean fuzz fuzz-short fuzz-short-logged install wheel accuracy-plot
.DEFAULT_GOAL := all

# Stamps under build/stamps record when a step last succeeded; a step re-runs only when one
# of its inputs is newer.  Generation reads spec/, generator/ and the version in pyproject.toml;
# the conformance check reads the built libraries, generated/, the vectors and the checkers.
STAMPS     := build/stamps
GEN_INPUTS := $(shell find spec generator -name '*.py' -o -name '*.j2') pyproject.toml
CHECK_INPUTS = $(TARGET_LIBRARIES) $(TARGET_RUNNERS) $(RUST_RUNNER) $(shell find generated -type f -not -path '*/__pycache__/*') \
               $(shell find conformance spec -name '*.py' -o -name '*.json' -o -name '*.c') $(VECTOR_TEXT)

# The hex-float text mirrors of the vectors (conformance/mirror.py), what the standalone C
# runners read: made from the checked-in JSON into build/vectors-text/ (float32/ under it),
# all of them again when a JSON file or the code that writes them changed.  The check makes
# them first (they are among its inputs); conformance.adapters also remakes a missing or
# stale one itself, for a runner started from Python without make.
TEXT_DIR    := build/vectors-text
VECTOR_JSON := $(filter-out %/index.json,$(wildcard conformance/vectors/*.json conformance/vectors/float32/*.json))
VECTOR_TEXT := $(patsubst conformance/vectors/%.json,$(TEXT_DIR)/%.txt,$(VECTOR_JSON))
MIRROR_SRC  := conformance/mirror.py conformance/shapes.py conformance/vector_io.py

# Where `make` keeps the conformance table and its summary, and options it gives the check
# (python -m conformance.report --help; the tests check one target into a directory of theirs).
REPORT_DIR   := build
REPORT_FLAGS :=
TABLE         = $(REPORT_DIR)/conformance.txt
SUMMARY       = $(REPORT_DIR)/conformance-summary.txt

# The sub-makes run the steps in order and re-read generated/targets.mk after generation;
# each step prints one line (its tool's output goes to a log under build/, or, for the
# compiler, only its warnings and errors), then comes the summary, last.
SUBMAKE := $(MAKE) --no-print-directory
all: ## set up, regenerate (if spec/ or generator/ changed), build, check (if anything changed): one line each, then a summary
	@if $(SUBMAKE) -q .venv/.setup-done; then echo "setup: current (.venv)"; \
	else $(SUBMAKE) -s .venv/.setup-done || exit 1; fi
	@if $(SUBMAKE) -q $(STAMPS)/generate; then echo "generate: current (spec/, generator/ and the version unchanged; \`make generate\` forces it)"; \
	else $(SUBMAKE) -s $(STAMPS)/generate || exit 1; fi
	@if $(SUBMAKE) -q build; then echo "build: current (the C libraries, the Rust crate and the conformance runners)"; \
	else printf 'build: the C libraries, the Rust crate and the conformance runners ... '; $(SUBMAKE) -s build || exit 1; echo done; fi
	@[ -e $(SUMMARY) ] || rm -f $(STAMPS)/check
	@if $(SUBMAKE) -q $(STAMPS)/check; then echo "check: current (nothing it reads changed; \`make check\` forces it)"; \
	else $(SUBMAKE) -s $(STAMPS)/check || exit 1; fi
	@echo && cat $(SUMMARY)

help: ## list the targets
	@echo "make [target]   (the default is all)"
	@awk 'BEGIN {FS = ":[^#]*## "} /^[a-zA-Z_-]+:[^#]*## / {printf "  %-18s %s\n", $$1, $$2}' $(firstword $(MAKEFILE_LIST))

setup: .venv/.setup-done ## the virtualenv with every tool (tools/setup.sh), once per change of pyproject.toml

# its output in build/setup.log, its warnings (stderr) after the step's line
.venv/.setup-done: pyproject.toml tools/setup.sh
	@mkdir -p build
	@printf 'setup: .venv and the tools (tools/setup.sh, log: build/setup.log) ... '
	@bash tools/setup.sh > build/setup.log 2> build/setup.err; rc=$$?; \
	if [ $$rc -eq 0 ]; then echo done; else echo FAILED; tail -n 20 build/setup.log; fi; \
	cat build/setup.err >&2; exit $$rc
	@touch $@

generate: setup ## regenerate generated/ and docs/reference/ from the spec (always)
	$(PY) -m generator
	@mkdir -p $(STAMPS) && touch $(STAMPS)/generate

# the generation as `make` runs it: its per-entry lines in build/generate.log, its last
# line (what it wrote, how long it took) on the step's line.  Where the checked-in
# generated/ records the digest of spec/, generator/ and the version as they are
# (generated/inputs.sha256: a fresh clone, or a touch without a change), it is reused, not
# regenerated; tests/test_generated_current.py proves a cold generation writes exactly it.
$(STAMPS)/generate: $(GEN_INPUTS) | .venv/.setup-done
	@mkdir -p $(STAMPS) build
	@if $(PY) -m generator --current; then \
	    echo "generate: current (generated/inputs.sha256 records spec/, generator/ and the version as they are)"; \
	else printf 'generate: spec/ -> generated/, docs/reference/ (log: build/generate.log) ... '; \
	    $(PY) -m generator > build/generate.log || { rc=$$?; echo FAILED; tail -n 20 build/generate.log; exit $$rc; }; \
	    tail -n 1 build/generate.log; fi
	@touch $@

check-generated: setup ## fail with a diff if generated/ or docs/reference/ is stale
	$(PY) -m generator --check --quiet

# the C targets' libraries and conformance runners: rules generated from each target's
# description (generator/targets/<name>/), see generated/targets.mk
include generated/targets.mk

# the Rust targets: the crate generated/rust/ (f64 at its root, f32 in quatspec::f32) and its
# conformance runners (binaries of the crate, quatspec-verify's --cmd protocol), built by
# cargo into build/rust/ in one run; cargo says nothing unless it warns or fails.
# (Cargo.lock stays out of git: the crate has no dependency.)
RUST_RUNNER := build/rust/release/quatspec-conformance build/rust/release/quatspec-conformance-f32
RUST_SRC    := $(shell find generated/rust -name '*.rs' -o -name Cargo.toml 2>/dev/null)
$(RUST_RUNNER) &: $(RUST_SRC)
	@command -v cargo >/dev/null || { echo "build: the Rust target needs cargo (https://rustup.rs)" >&2; exit 1; }
	@cargo build --release --quiet --manifest-path generated/rust/Cargo.toml --target-dir build/rust
	@touch $(RUST_RUNNER)

build: $(TARGET_LIBRARIES) $(TARGET_RUNNERS) $(RUST_RUNNER) ## compile every C target's libraries and conformance runner, and the Rust crate

c-runner: $(RUNNER) $(VECTOR_TEXT)

# make install PREFIX=/opt/quatspec (DESTDIR for staging): per C target its headers, static
# and shared library (SONAME, versioned), pkg-config file, and the CMake package
# (find_package(quatspec)); the rules come from generated/install.mk, made from the target
# descriptions.  CMakeLists.txt installs the same with CMake.
PREFIX     ?= /usr/local
LIBDIR     ?= $(PREFIX)/lib
INCLUDEDIR ?= $(PREFIX)/include
include generated/install.mk

install: $(INSTALL_TARGETS) ## install the C libraries, headers, pkg-config files and CMake package under PREFIX

# the Python wheel with the compiled kernels (scikit-build-core + CMakeLists.txt), into dist/
wheel: setup ## build the Python wheel into dist/ (what `pip wheel .` makes)
	$(PY) -m pip wheel . --no-build-isolation --no-deps -w dist

# the runner and the library together under AddressSanitizer + UBSan (make test runs it);
# SAN_CC picks the compiler (gcc or clang)
SAN_CC ?= $(CC)
c-runner-sanitize: $(BUILD)/sanitize-$(notdir $(SAN_CC))/qs_conformance $(VECTOR_TEXT)

$(BUILD)/sanitize-%/qs_conformance: $(RSRC) $(RHDR) $(CSRC)
	@mkdir -p $(dir $@)
	$* $(CSTD) $(SANITIZE) -Igenerated/c $(RSRC) $(CSRC) -lm -o $@

# the C build matrix: gcc and clang x {-O2, -O3 -march=native} x FMA contraction {the
# compiler's default, -ffp-contract=fast}, each cell warning-free under the strict flags and
# over every vector; the cells are the test suite's (tests/_cbuild.py CELLS), which
# `make test` runs with the rest
c-matrix: setup ## every C build cell (gcc, clang x -O2, -O3 -march=native x contraction): warning-free, every vector
	$(PY) -m pytest -q -p no:cacheprovider tests/test_c_build.py::test_compiles_without_warnings \
	    tests/test_conformance_c_runner.py::test_every_build_cell_passes_every_op

# Eigen 3.4 behind the verify protocol (Debian libeigen3-dev); verify also builds it on demand
CXX ?= g++
eigen-adapter: build/eigen_adapter

build/eigen_adapter: conformance/eigen_adapter/eigen_adapter.cpp
	@mkdir -p build
	$(CXX) -std=c++17 -O2 -Wall -Wextra -I/usr/include/eigen3 $< -o $@

# how the shipped adapters (rowan, scipy, numpy-quaternion, pyquaternion, transforms3d,
# pytransform3d, jaxlie, Eigen) fare against the vectors (committed)
conformance-report: setup eigen-adapter ## docs/conformance-report.md and docs/verify-findings.md: the shipped adapters against the vectors
	$(PY) -m conformance.verify --report docs/conformance-report.md --findings docs/verify-findings.md

# accuracy against rotation angle, quatspec and the libraries above (docs/accuracy.png, shown
# in the README, and its data docs/accuracy.json).  matplotlib is installed on the fly, as
# `make bench` does: it is no dependency of quatspec or of the tests.
accuracy-plot: setup eigen-adapter ## docs/accuracy.{json,png}: error in eps against rotation angle, quatspec vs the libraries
	$(PY) -m pip install --quiet "matplotlib>=3.7"
	$(PY) -m tools.accuracy --plot

vectors: setup ## recompute the conformance vectors from the spec at 60 digits (~2 min)
	$(PY) -m conformance.vectors

vectors-text: $(VECTOR_TEXT) ## the hex-float text mirrors of the vectors, for the C runner, in build/vectors-text/

# one run writes them all (a grouped target): a second ~1 s, where one process per file
# would start Python 200 times
$(VECTOR_TEXT) &: $(VECTOR_JSON) $(MIRROR_SRC) | .venv/.setup-done
	@$(PY) -m conformance.vectors --mirror > /dev/null

# what `make test` asks in seconds (the digests in index.json and a sample of every op's
# cases, tests/test_vectors_current.py), asked in full: every case computed again
vectors-check: setup ## fail if any conformance vector is stale, every case computed again (~2 min; CI runs it)
	$(PY) -m conformance.vectors --check

check: setup build $(VECTOR_TEXT) ## check every target against the vectors (always) and print the table
	$(PY) -m conformance.report

# the check as `make` runs it: only when something it reads changed; the table goes to
# $(TABLE) and the summary to $(SUMMARY), which `make` prints (the progress: one line on
# stderr, live).  A failing check prints its summary and leaves the stamp stale.
$(STAMPS)/check: $(CHECK_INPUTS) | .venv/.setup-done
	@mkdir -p $(STAMPS) $(REPORT_DIR)
	@$(PY) -m conformance.report --table $(TABLE) $(REPORT_FLAGS) > $(SUMMARY).new; rc=$$?; \
	if [ $$rc -ne 0 ]; then cat $(SUMMARY).new; rm -f $(SUMMARY).new; exit $$rc; fi
	@mv $(SUMMARY).new $(SUMMARY)
	@touch $@

# ruff (lint + format) and mypy over the hand-written Python
LINTED := spec generator conformance tools tests bench fuzz examples docs
lint: setup ## ruff check, ruff format --check and mypy over the hand-written Python
	$(PY) -m ruff check $(LINTED)
	$(PY) -m ruff format --check $(LINTED)
	$(PY) -m mypy spec generator conformance tools tests bench fuzz

# make test: lint, the short fuzz run (its output in a log, one summary line here), then
# pytest (which builds and checks the C build matrix too), so that pytest's summary is the
# last thing it prints (exit 5 = no test collected: a failure, not a pass); and the work
# tree as it was (git status before = after).
GIT_STATUS := git status --porcelain --untracked-files=all
FUZZ_LOG := build/fuzz/fuzz-short.log
test: setup lint build ## lint, the short fuzz run (log in build/fuzz/), then the test suite (the C build matrix with it)
	@mkdir -p build/fuzz
	@if git rev-parse --git-dir >/dev/null 2>&1; then $(GIT_STATUS) > build/git-status-before; fi
	$(MAKE) --no-print-directory fuzz-short-logged
	@$(PY) -m pytest; rc=$$?; if [ $$rc -eq 5 ]; then echo "make test: no tests collected" >&2; exit 1; fi; \
	if [ $$rc -eq 0 ] && [ -f build/git-status-before ]; then $(GIT_STATUS) | diff -u build/git-status-before - \
	    || { echo "make test: the work tree changed (git status above)" >&2; exit 1; }; fi; exit $$rc

# SOPHUS_DIR=<a Sophus checkout> adds Sophus SO3 log/exp (docs/benchmarks.md); `python -m bench
# --only c` writes build/bench/partial/ and leaves bench/results/ alone
bench: setup build ## benchmarks against the anchors, goals table in bench/results/results.md (installs them; minutes)
	$(PY) -m bench

clean: ## remove build/ (stamps, libraries, logs)
	rm -rf build

# Fuzzing: a libFuzzer target over every generated C function under ASan+UBSan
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

fuzz: $(FUZZ_BIN) build ## libFuzzer over every C function, then C against NumPy (FUZZ_SECONDS each)
	mkdir -p build/fuzz/corpus
	$(FUZZ_BIN) -max_total_time=$(FUZZ_SECONDS) $(FUZZ_FLAGS) build/fuzz/corpus fuzz/corpus
	PYTHONPATH=.:generated/python $(PY) -m fuzz.differential --seconds $(FUZZ_SECONDS)

fuzz-short: $(FUZZ_BIN) build ## the bounded fuzz run `make test` does
	mkdir -p build/fuzz/corpus
	$(FUZZ_BIN) -runs=20000 $(FUZZ_FLAGS) build/fuzz/corpus fuzz/corpus
	PYTHONPATH=.:generated/python $(PY) -m fuzz.differential --seconds 5

# fuzz-short with its output in $(FUZZ_LOG) and one summary line (how `make test` runs it,
# beside the C matrix)
fuzz-short-logged:
	@mkdir -p build/fuzz
	@if $(MAKE) --no-print-directory fuzz-short > $(FUZZ_LOG) 2>&1; then \
	    echo "fuzz-short: passed: $$(grep -h '^Done ' $(FUZZ_LOG) | tail -1); $$(grep -h '^differential fuzz:' $(FUZZ_LOG) | tail -1) (log: $(FUZZ_LOG))"; \
	else tail -n 30 $(FUZZ_LOG); echo "fuzz-short: FAILED (log: $(FUZZ_LOG))" >&2; exit 1; fi
