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
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -e '.[dev]'

# clang (second compiler for the warning check and sanitizers), valgrind, g++ and Eigen; Debian only,
# and only as root: elsewhere install them yourself or the tests that need them fail.
need=()
command -v clang >/dev/null || need+=(clang)
command -v valgrind >/dev/null || need+=(valgrind)
# libFuzzer's runtime for `make fuzz` / `make fuzz-short` (Debian ships it apart from clang)
if command -v dpkg >/dev/null && ! dpkg -s libclang-rt-14-dev >/dev/null 2>&1; then need+=(libclang-rt-14-dev); fi
command -v g++ >/dev/null || need+=(g++)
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
if command -v "${CC:-cc}" >/dev/null; then
    make -s build
else
    echo "setup: no C compiler: quatspec's NumPy package will use its pure-NumPy code" >&2
fi
echo "setup: done"
