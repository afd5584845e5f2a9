"""What the generator tells a user about their spec file: a refused entry's hint names only
what the entry contains, and a package named like its spec file is warned about (run from
the file's folder, Python imports the file instead of the package)."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
HEAD = "import sympy as sp\n\nfrom spec import Q, V, S, magnitude, op, where\n\n"
WHERE_HINT = "feed the side of where() that is not taken a safe argument"


def _generate(path, out, *extra):
    args = [sys.executable, "-m", "generator", "--spec", str(path), "--out", str(out), "--no-cache", *extra]
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True)


def _spec(tmp_path, name, body):
    path = tmp_path / f"{name}.py"
    path.write_text(HEAD + textwrap.dedent(body))
    return path


def test_an_entry_without_where_gets_no_where_hint(tmp_path):
    path = _spec(
        tmp_path,
        "no_branch",
        """
        @op(doc="v / |v|, no branch at all.", inputs={"v": V}, outputs={"r": V}, tol=8)
        def direction(v):
            return v / magnitude(*v)
        """,
    )
    res = _generate(path, tmp_path / "out", "--target", "numpy")
    assert res.returncode == 2, res.stdout + res.stderr
    msg = res.stderr.strip().splitlines()[-1]
    assert "spec entry 'direction'" in msg and "at ordinary inputs (v=[0.0, 0.0, 0.0])" in msg, msg
    assert WHERE_HINT not in msg and "branch around the point with where(" in msg, msg


def test_an_untaken_where_side_gets_the_where_hint(tmp_path):
    path = _spec(
        tmp_path,
        "untaken",
        """
        @op(doc="v / |v| where |v| > 0, the division not guarded.", inputs={"v": V}, outputs={"r": V}, tol=8)
        def direction(v):
            n = magnitude(*v)
            return where(n > 0, v / n, v)
        """,
    )
    res = _generate(path, tmp_path / "out", "--target", "numpy")
    assert res.returncode == 2, res.stdout + res.stderr
    assert WHERE_HINT in res.stderr.strip().splitlines()[-1], res.stderr


def test_a_package_named_like_its_spec_file_is_warned_about(tmp_path):
    path = _spec(
        tmp_path,
        "tilt",
        """
        @op(doc="The x component of q.", inputs={"q": Q}, outputs={"r": S}, tol=1)
        def first(q):
            return q[1]
        """,
    )
    res = _generate(path, tmp_path / "out", "--target", "numpy")
    assert res.returncode == 0, res.stderr
    assert "warning: the Python package 'tilt' has the name of its spec file tilt.py" in res.stderr, res.stderr
    assert "--name tilt_gen" in res.stderr
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
    env["PYTHONPATH"] = str(tmp_path / "out" / "python")
    probe = ["-c", "import importlib.util; print(importlib.util.find_spec('tilt').origin)"]
    found = subprocess.run([sys.executable, *probe], cwd=tmp_path, env=env, capture_output=True, text=True)
    # what the warning says: from the spec file's folder `import tilt` is the spec file
    assert found.stdout.strip() == str(path), found

    named = _generate(path, tmp_path / "out", "--target", "numpy", "--name", "tilt_gen")
    assert named.returncode == 0 and "warning" not in named.stderr, named.stderr
    probe = ["-c", "import tilt_gen; print(tilt_gen.first([1.0, 0.5, 0, 0]))"]
    ok = subprocess.run([sys.executable, *probe], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert ok.returncode == 0 and float(ok.stdout) == 0.5, ok.stderr
