"""The NumPy package's loader of the compiled path (quatspec._native): a C library is used
only after a child process has run its self-test, so a bad build never changes this
process's floating-point state; every rejection is a RuntimeWarning naming the library and
the reason; quatspec.backend() says which path runs and why."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import _cbuild
import pytest
from conftest import ROOT, STRICT

C = ROOT / "generated/c"
FAST_MATH = ("-std=c99", "-O1", "-fPIC", "-ffast-math", "-DQUATSPEC_ALLOW_FAST_MATH")
PLAIN_O1 = ("-std=c99", "-O1", "-fPIC")
CONTRACTED = (*STRICT, "-fPIC", "-O2", "-mfma", "-ffp-contract=fast", f"-I{C}")


def _without_pragmas() -> Path:
    """quatspec.c without its #pragma lines (FP_CONTRACT OFF among them), in the session's
    object directory: written once, at collection, so that its compile can start early."""
    path = _cbuild.directory() / "quatspec-without-pragmas.c"
    if not path.exists():
        text = (C / "quatspec.c").read_text()
        path.write_text("".join(ln for ln in text.splitlines(True) if not ln.startswith("#pragma")))
    return path


PREFETCH = [("gcc", FAST_MATH, C / "quatspec.c"), ("gcc", PLAIN_O1, C / "quatspec_batch.c")]
PREFETCH += [("clang", CONTRACTED, _without_pragmas()), ("clang", CONTRACTED, C / "quatspec_batch.c")]
# prints the backend, then a subnormal times a run-time 1.0: 0.0 if the process flushes
PROBE = (
    "import sys, numpy as np, quatspec; b = quatspec.backend();"
    " print(b.name, b.library, np.float64(5e-324) * np.float64(len(sys.argv)), sep='|'); print(b.reason)"
)


def _child(code=PROBE, **env):
    full = {k: v for k, v in os.environ.items() if k not in ("QUATSPEC_LIBRARY", "QUATSPEC_PURE_NUMPY")}
    full.update(env)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, cwd=ROOT)
    assert res.returncode == 0, res.stdout + res.stderr
    return res.stdout.strip().splitlines(), res.stderr


@pytest.fixture(scope="module")
def fast_math_objects():
    """quatspec.c compiled with -ffast-math (opted in), quatspec_batch.c without."""
    fast = _cbuild.compile_object("gcc", FAST_MATH, C / "quatspec.c").ok()
    batch = _cbuild.compile_object("gcc", PLAIN_O1, C / "quatspec_batch.c").ok()
    return fast, batch


def test_good_library_is_used_and_says_so(c_library):
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(c_library))
    assert line == f"compiled|{c_library}|5e-324", line
    assert "self-test passed" in reason and err == ""


def test_library_linked_with_fast_math_is_refused_and_cannot_flush_this_process(fast_math_objects, tmp_path):
    lib = tmp_path / "libftz.so"
    subprocess.run(["gcc", "-shared", "-ffast-math", *map(str, fast_math_objects), "-o", str(lib), "-lm"], check=True)
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(lib))
    assert line == "pure-numpy|None|5e-324", line  # the subnormal survives in the importing process
    assert "RuntimeWarning" in err and str(lib) in err and "flush-to-zero" in err, err
    assert str(lib) in reason and "flush-to-zero" in reason


def test_library_compiled_with_fast_math_is_refused_by_the_sweep(fast_math_objects, tmp_path):
    lib = tmp_path / "libfinite.so"
    subprocess.run(["gcc", "-shared", *map(str, fast_math_objects), "-o", str(lib), "-lm"], check=True)
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(lib))
    assert line == "pure-numpy|None|5e-324", line
    assert str(lib) in err and "NumPy code" in err, err


def test_contracted_library_is_refused(tmp_path):
    if "fma" not in Path("/proc/cpuinfo").read_text().split():
        pytest.skip("this CPU has no FMA instructions: no contracted library can run here")
    lib = _cbuild.copy_to(
        _cbuild.shared("clang", CONTRACTED, [_without_pragmas(), C / "quatspec_batch.c"]), tmp_path / "libfma.so"
    )
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(lib))
    assert line == "pure-numpy|None|5e-324", line
    assert str(lib) in err and "contraction" in err, err


def test_missing_or_foreign_library_named_by_the_variable_warns(tmp_path):
    missing = tmp_path / "missing.so"
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(missing))
    assert line == "pure-numpy|None|5e-324" and "RuntimeWarning" in err and str(missing) in err, err
    assert "does not exist" in reason
    src = tmp_path / "other.c"
    src.write_text('const char *qs_batch_fingerprint(void) { return "0000000000000000"; }\n')
    other = tmp_path / "libother.so"
    subprocess.run(["cc", "-shared", "-fPIC", str(src), "-o", str(other)], check=True)
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(other))
    assert line == "pure-numpy|None|5e-324" and str(other) in err and "another spec" in err, err


def test_pure_numpy_switch_is_the_reason(c_library):
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(c_library), QUATSPEC_PURE_NUMPY="1")
    assert line == "pure-numpy|None|5e-324" and "QUATSPEC_PURE_NUMPY" in reason and err == ""


def test_verdict_is_cached_per_library_content(c_library, tmp_path):
    """The second process reads the verdict instead of running the check again: a verdict
    edited in the cache is what it then follows."""
    lib = tmp_path / "libquatspec.so"
    shutil.copy(c_library, lib)
    cache = tmp_path / "cache"
    (line, _), _ = _child(QUATSPEC_LIBRARY=str(lib), QUATSPEC_CACHE_DIR=str(cache))
    assert line.startswith("compiled|")
    (verdict,) = cache.glob("selftest-*.json")
    verdict.write_text('{"passed": false, "reason": "edited verdict"}')
    (line, reason), err = _child(QUATSPEC_LIBRARY=str(lib), QUATSPEC_CACHE_DIR=str(cache))
    assert line.startswith("pure-numpy|") and "edited verdict" in err
    with open(lib, "ab") as f:  # other content, other verdict: checked afresh
        f.write(b"\0")
    (line, _), _ = _child(QUATSPEC_LIBRARY=str(lib), QUATSPEC_CACHE_DIR=str(cache))
    assert line.startswith("compiled|")


def test_backend_is_public_and_documented():
    import quatspec

    b = quatspec.backend()
    assert b.name in ("compiled", "pure-numpy") and isinstance(b.reason, str) and b.reason
    assert (b.library is None) == (b.name == "pure-numpy")
    readme = (ROOT / "README.md").read_text()
    assert "quatspec.backend()" in readme and "QUATSPEC_LIBRARY" in readme
