"""The Makefile's bookkeeping: `make help`, and stamps that re-run generation and the
conformance check exactly when something they read is newer (checked with `make -q` and
`make -n` on stamps in a temporary directory, so nothing here runs the steps themselves).
`make`'s output: one line per step, then the conformance summary last (its check run on
one target into a temporary directory, generation never).  And CMakeLists.txt's build
type: Release when none is given (configured only, nothing compiled)."""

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
        ("generate", "-m generator", "spec/vocabulary.py"),
        ("generate", "-m generator", "generator/targets/numpy/templates/group.pyi.j2"),
        ("check", "-m conformance.report", "conformance/vectors/log.json"),
        ("check", "-m conformance.report", "generated/python/quatspec/exp_log.py"),
    ],
)
def test_a_step_reruns_exactly_when_an_input_is_newer(tmp_path, stamp, command, an_input):
    # the check reads the libraries and the vectors' text mirrors: make them current first
    assert make("build", "vectors-text").returncode == 0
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


@pytest.mark.parametrize("json", ["conformance/vectors/log.json", "conformance/vectors/float32/slerp.json"])
def test_the_check_makes_the_text_mirrors_first_from_a_newer_json(tmp_path, json):
    """The C runners read build/vectors-text/ (made from the checked-in JSON, never checked
    in): a JSON newer than the mirrors (make -W: as if just changed) remakes them, before the
    check; with nothing newer they are current."""
    assert make("build", "vectors-text").returncode == 0
    assert make("-q", "vectors-text").returncode == 0
    stamps = f"STAMPS={tmp_path}"
    (tmp_path / "check").touch()
    future = time.time() + 86400
    os.utime(tmp_path / "check", (future, future))
    assert make("-q", "-W", json, "vectors-text").returncode == 1
    plan = make("-n", "-W", json, stamps, str(tmp_path / "check")).stdout
    assert "-m conformance.vectors --mirror" in plan and "-m conformance.report" in plan, plan
    assert plan.index("-m conformance.vectors --mirror") < plan.index("-m conformance.report"), plan


def test_make_prints_a_line_per_step_and_the_summary_last(tmp_path):
    """`make` prints its summary in the last lines a terminal
    shows, the full table in a file; a second `make` prints the same summary."""
    assert make("build").returncode == 0
    stamps = tmp_path / "stamps"
    stamps.mkdir()
    (stamps / "generate").touch()
    future = time.time() + 86400  # never regenerate generated/ here
    os.utime(stamps / "generate", (future, future))
    args = [f"STAMPS={stamps}", f"REPORT_DIR={tmp_path}", "REPORT_FLAGS=--target c-runner"]
    table = tmp_path / "conformance.txt"
    for run, check_line in ((1, "check: 1 target x "), (2, "check: current")):
        res = subprocess.run(
            ["make", "--no-print-directory", *args],
            cwd=ROOT,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        lines = res.stdout.splitlines()
        assert res.returncode == 0, res.stdout
        steps = [x for x in lines if x.startswith(("setup:", "generate:", "build:", "check:"))]
        assert [x.split(":")[0] for x in steps] == ["setup", "generate", "build", "check"], res.stdout
        assert steps[-1].startswith(check_line), (run, steps[-1])
        assert not any(x.startswith("|") for x in lines), "the table is in the file, not on the terminal"
        tail = lines[-10:]
        assert tail[-1] == f"full table: {table}", tail
        assert tail[-2].startswith("all targets conform: "), tail
        assert any(re.match(r"  c-runner +(\d+)/\1 +value [\d.]+ \(\w+\) +Jacobian", x) for x in tail), tail
        # the summary and the table come from the same results
        assert table.read_text().splitlines()[-1] == tail[-2]
        assert "| op " in table.read_text()


def test_the_summary_names_a_failing_target_its_ops_and_worst_case():
    from conformance import judge, report, runner, targets

    def result(op, failing):
        r = runner.OpResult(op=op, tolerance_eps=4)
        r.all = runner.Tally(total=10, passed=10 - failing, failed=failing, worst_value=2.0 + 1e3 * failing)
        r.failures = [
            judge.CaseVerdict(case=f"{op}-{k}", tags=[], category="ordinary", status="fail", what="value", error=1e3)
            for k in range(failing)
        ]
        return r

    chosen = [c for c in targets.checks() if c.id in ("c", "numpy")]
    results = {"c": [result("log", 0), result("exp", 0)], "numpy": [result("log", 2), result("exp", 0)]}
    lines = report.summary(results, chosen, "build/conformance.txt").splitlines()
    assert re.match(r"  c +20/20 +value 2\.00 \(log\)$", lines[1]), lines
    assert re.match(r"  numpy +18/20 +value 2002\.00 \(log\) +FAIL: log$", lines[2]), lines
    assert lines[3] == "  numpy: log fails worst at case 'log-0' (value): 1e+03 eps"
    assert lines[-2:] == ["FAILED: 38 of 40 case checks passed", "full table: build/conformance.txt"]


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
