#!/usr/bin/env bash
# Set up a fresh machine for quatspec: a virtualenv with the Python dependencies and,
# where we may install system packages, the C compilers the tests use.
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON=${PYTHON:-python3}
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "setup: quatspec needs Python >= 3.11 (casadi 3.8 ships cp311-abi3 wheels only)" >&2
    exit 1
fi
step() { echo "setup [$1/6] $2"; }
step 1 "virtualenv .venv"
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
step 2 "pip (>= 25.1 for dependency groups)"
.venv/bin/python -m pip install --quiet --upgrade pip
step 3 "the project's tools: pip install --group dev (pyproject.toml)"
.venv/bin/python -m pip install --quiet --group dev
# The working tree is what runs: generated/python on the virtualenv's path, not an installed
# copy (`pip install .` is for users; tests/test_packaging.py checks it in a separate venv).
step 4 "generated/python on .venv's path"
if .venv/bin/python -m pip show --quiet quatspec >/dev/null 2>&1; then
    .venv/bin/python -m pip uninstall --quiet --yes quatspec  # an older setup's editable install
fi
rm -rf generated/python/*.egg-info  # and its metadata, which would shadow the real version
site=$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')
echo "$PWD/generated/python" > "$site/quatspec-worktree.pth"

step 5 "system packages (compilers, cmake, pkg-config, valgrind, Eigen)"
# clang (second compiler for the warning check and sanitizers), valgrind, g++ and Eigen; Debian only,
# and only as root: elsewhere install them yourself or the tests that need them fail.
need=()
command -v clang >/dev/null || need+=(clang)
command -v valgrind >/dev/null || need+=(valgrind)
# libFuzzer's runtime for `make fuzz` / `make fuzz-short` (Debian ships it apart from clang)
if command -v dpkg >/dev/null && ! dpkg -s libclang-rt-14-dev >/dev/null 2>&1; then need+=(libclang-rt-14-dev); fi
command -v g++ >/dev/null || need+=(g++)
# the C package: CMakeLists.txt and the consumer tests (tests/test_packaging.py)
command -v cmake >/dev/null || need+=(cmake)
command -v pkg-config >/dev/null || need+=(pkg-config)
# Eigen 3.4 headers for the verify adapter conformance/eigen_adapter
[ -e /usr/include/eigen3/Eigen/Geometry ] || need+=(libeigen3-dev)
if [ ${#need[@]} -gt 0 ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        echo "setup: installing ${need[*]}"
        apt-get update -qq >/dev/null
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
    else
        echo "setup: please install ${need[*]} (needed by the C tests and the Eigen verify adapter)" >&2
    fi
fi
# the C library, with the batch kernels the NumPy package loads when it finds them
# (build/c/libquatspec.so); without a compiler the package runs its pure-NumPy code
step 6 "the C libraries (make build)"
if command -v "${CC:-cc}" >/dev/null; then
    make -s build
else
    echo "setup: no C compiler: quatspec's NumPy package will use its pure-NumPy code" >&2
fi
echo "setup: done"
