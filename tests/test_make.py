"""The Makefile's bookkeeping: `make help`, and stamps that re-run generation and the
conformance check exactly when something they read is newer (checked with `make -q` and
`make -n` on stamps in a temporary directory, so nothing here runs the steps themselves).
And CMakeLists.txt's build type: Release when none is given (configured only, nothing
compiled)."""

import json
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def make(*args):
    return subprocess.run(["make", "--no-print-directory", *args], cwd=ROOT, capture_output=True, text=True)


def test_help_lists_the_targets():
    out = make("help").stdout
    for target in ("all", "setup", "generate", "build", "check", "test", "lint", "install", "wheel", "accuracy-plot"):
        assert f"\n  {target} " in out, target


@pytest.mark.parametrize(
    "stamp, command, an_input",
    [
        ("generate", "-m generator", "spec/core.py"),
        ("generate", "-m generator", "generator/targets/numpy/templates/group.pyi.j2"),
        ("check", "-m conformance.report", "conformance/vectors/log.json"),
        ("check", "-m conformance.report", "generated/python/quatspec/exp_log.py"),
    ],
)
def test_a_step_reruns_exactly_when_an_input_is_newer(tmp_path, stamp, command, an_input):
    assert make("build").returncode == 0  # the check reads the libraries: make them current first
    stamps = f"STAMPS={tmp_path}"
    target = tmp_path / stamp
    target.touch()
    future = time.time() + 86400  # newer than every input
    os.utime(target, (future, future))
    assert make("-q", stamps, str(target)).returncode == 0, "up to date, yet make would run it"
    assert command not in make("-n", stamps, str(target)).stdout
    older = ROOT.joinpath(an_input).stat().st_mtime - 1
    os.utime(target, (older, older))
    assert make("-q", stamps, str(target)).returncode == 1
    assert command in make("-n", stamps, str(target)).stdout


@pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")
@pytest.mark.parametrize("given, expected", [(None, "Release"), ("", ""), ("Debug", "Debug")])
def test_cmake_builds_release_unless_told_otherwise(tmp_path, given, expected):
    """`cmake -S . -B b` with no build type compiles at -O3 (as the wheel does); an
    explicit -DCMAKE_BUILD_TYPE, even an empty one (tests/test_packaging.py's -O0 build),
    is kept."""
    cmd = ["cmake", "-S", ROOT, "-B", tmp_path, "-DCMAKE_EXPORT_COMPILE_COMMANDS=ON"]
    if given is not None:
        cmd.append(f"-DCMAKE_BUILD_TYPE={given}")
    env = {k: v for k, v in os.environ.items() if k != "CMAKE_BUILD_TYPE"}
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    assert res.returncode == 0, res.stdout + res.stderr
    cache = (tmp_path / "CMakeCache.txt").read_text()
    assert re.search(rf"^CMAKE_BUILD_TYPE:\w+={expected}$", cache, re.M), "the cache's build type"
    commands = [c["command"] for c in json.loads((tmp_path / "compile_commands.json").read_text())]
    assert commands, "no compile command"
    optimised = [bool(re.search(r"(^| )-O[23]( |$)", c)) for c in commands]
    assert all(optimised) if expected == "Release" else not any(optimised), commands
