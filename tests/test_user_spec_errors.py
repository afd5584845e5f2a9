"""A user's spec module: its entries stay out of quatspec's catalog, and a malformed entry
fails the generator with one line naming the entry and its file (and line)."""

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import sympy as sp

import spec
import spec.catalog as qs
import spec.user
from spec.errors import SpecError
from spec.registry import REGISTRY, UNSTATED

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "user_spec" / "my_residuals.py"
HEAD = "import sympy as sp\n\nimport spec.catalog as qs\nfrom spec import Q, V, S, magnitude, op, where\n\n"


def _module(tmp_path, body, name="bad_entries"):
    path = tmp_path / f"{name}.py"
    path.write_text(HEAD + textwrap.dedent(body))
    return path


def _generate(path, out, *extra):
    args = [sys.executable, "-m", "generator", "--spec", str(path), "--out", str(out), "--no-cache", *extra]
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True)


def _line_of(path, text):
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


def _fails_naming(res, path, entry, line, what):
    assert res.returncode == 2, res.stdout + res.stderr
    msg = res.stderr.strip().splitlines()[-1]
    assert msg.startswith(f"generator: {path}:{line}: spec entry '{entry}': "), msg
    assert what in msg, msg
    return msg


def test_an_unknown_symbol_names_the_entry_and_file(tmp_path):
    path = _module(
        tmp_path,
        """
        @op(doc="Uses a symbol that is not an input.", inputs={"q": Q, "v": V}, outputs={"r": V}, tol=8)
        def stray_symbol(q, v):
            return qs.rotate(q, v) * sp.Symbol("x", real=True)
        """,
    )
    res = _generate(path, tmp_path / "out")
    _fails_naming(res, path, "stray_symbol", _line_of(path, "@op("), "refers to x, which is neither an input nor")
    assert not (tmp_path / "out").exists()  # nothing written


def test_a_missing_doc_names_the_entry_and_file(tmp_path):
    path = _module(
        tmp_path,
        """
        @op(inputs={"q": Q}, outputs={"r": S}, tol=8)
        def undocumented(q):
            return q[0]
        """,
    )
    res = _generate(path, tmp_path / "out")
    _fails_naming(res, path, "undocumented", _line_of(path, "@op("), "doc must be one non-empty line")


def test_an_unguarded_branch_names_the_entry_and_file(tmp_path):
    path = _module(
        tmp_path,
        """
        @op(doc="v / |v|, with the division not guarded.", inputs={"v": V}, outputs={"r": V}, tol=8)
        def direction(v):
            n = magnitude(*v)
            return where(n > 0, v / n, v)
        """,
    )
    res = _generate(path, tmp_path / "out")
    msg = _fails_naming(res, path, "direction", _line_of(path, "@op("), "at ordinary inputs")
    assert ("is inf" in msg or "is nan" in msg) and "(v=[0.0, 0.0, 0.0])" in msg and "safe argument (guard)" in msg


def test_an_unknown_catalog_entry_names_the_entry_file_and_line(tmp_path):
    path = _module(
        tmp_path,
        """
        @op(doc="A typo in a catalog name.", inputs={"q": Q, "v": V}, outputs={"r": V}, tol=8)
        def typo(q, v):
            return qs.rotat(q, v)
        """,
    )
    res = _generate(path, tmp_path / "out")
    msg = _fails_naming(res, path, "typo", _line_of(path, "@op("), "spec.catalog has no entry 'rotat'")
    assert "did you mean rotate" in msg and f"(line {_line_of(path, 'qs.rotat')})" in msg


def test_a_catalog_entry_given_the_wrong_shape_says_which_argument(tmp_path):
    path = _module(
        tmp_path,
        """
        @op(doc="Arguments swapped.", inputs={"q": Q, "v": V}, outputs={"r": V}, tol=8)
        def swapped(q, v):
            return qs.rotate(v, q)
        """,
    )
    res = _generate(path, tmp_path / "out")
    _fails_naming(res, path, "swapped", _line_of(path, "@op("), "rotate(q, v): argument 'q' must be a 4-vector")


def test_a_failing_tangent_form_names_the_entry_file_and_line(tmp_path):
    path = _module(
        tmp_path,
        """
        def _form(q):
            return q[4], sp.zeros(1, 3)


        @op(doc="Its w component.", inputs={"q": Q}, outputs={"w": S}, tol=1, tangent_jacobians=True, tangent_form=_form)
        def w_of(q):
            return q[0]
        """,
    )
    res = _generate(path, tmp_path / "out")
    msg = _fails_naming(res, path, "w_of", _line_of(path, "@op("), "tangent_form failed: IndexError")
    assert f"(line {_line_of(path, 'q[4]')})" in msg and "Traceback" not in res.stderr


def test_an_error_outside_any_entry_names_the_file_and_line(tmp_path):
    path = _module(tmp_path, "X = undefined_name + 1\n")
    res = _generate(path, tmp_path / "out")
    assert res.returncode == 2
    assert f"generator: {path}:{_line_of(path, 'undefined_name')}: NameError" in res.stderr


def test_user_entries_never_join_quatspecs_catalog():
    before = dict(spec.OPS)
    module = spec.user.load(EXAMPLE)
    again = spec.user.load(EXAMPLE)  # a fresh registry each time: no "defined twice"
    assert list(module.ops) == list(again.ops) == ["gravity_residual", "attitude_control_error"]
    assert spec.OPS == before and REGISTRY is spec.OPS
    assert not set(module.ops) & set(spec.OPS)
    op = module.ops["gravity_residual"]
    assert op.group == "my_residuals" and Path(op.origin) == EXAMPLE and op.eq is None
    assert not hasattr(qs, "gravity_residual")


def test_eq_and_singular_are_optional_for_user_entries_only(tmp_path):
    path = _module(
        tmp_path,
        """
        @op(doc="Its w component.", inputs={"q": Q}, outputs={"w": S}, tol=1)
        def w_of(q):
            return q[0]
        """,
        name="minimal",
    )
    op = spec.user.load(path).ops["w_of"]
    assert op.eq is None and op.singular == UNSTATED
    # an entry of quatspec's own spec package must state both (nothing is registered)
    code = 'op(doc="d", inputs={"q": (4,)}, outputs={"w": ()}, tol=1, singular="none")(lambda q: q[0])'
    with pytest.raises(SpecError, match="eq= is required of quatspec's own entries"):
        exec(code, {"__name__": "spec._not_an_entry", "op": spec.op})
    assert spec.OPS == REGISTRY and "<lambda>" not in spec.OPS


def test_a_second_load_reads_the_helpers_as_they_are_then(tmp_path):
    # a spec module's own helper module, edited between two loads in one process (a
    # notebook): the second load runs the edited helper
    helper = tmp_path / "my_helpers.py"
    helper.write_text("def scaled(x):\n    return 2 * x\n")
    body = """
        import my_helpers

        @op(doc="Twice w.", inputs={"q": Q}, outputs={"w": S}, tol=1)
        def scaled_w(q):
            return my_helpers.scaled(q[0])
        """
    path = _module(tmp_path, body, name="uses_helpers")
    a = sp.Symbol("a")
    q = sp.Matrix([a, 0, 0, 0])
    assert spec.user.load(path).ops["scaled_w"].build(q) == 2 * a
    helper.write_text("def scaled(x):\n    return 3 * x\n")
    assert spec.user.load(path).ops["scaled_w"].build(q) == 3 * a
    # the edited helper is the one loaded now (inspect reads its source through it)
    assert sys.modules["my_helpers"].scaled(1) == 3


def test_a_user_module_is_not_named_like_a_package_it_would_shadow(tmp_path):
    path = tmp_path / "quatspec.py"
    path.write_text(HEAD)
    with pytest.raises(SpecError, match="would shadow a package"):
        spec.user.load(path)


def test_a_tangent_form_dividing_by_zero_at_a_check_input_names_the_entry(tmp_path):
    """1/t: finite at the float edge inputs (t = 0.25), a ZeroDivisionError in mpmath at the
    check's t = 0: one line naming the entry and the inputs, no traceback."""
    path = _module(
        tmp_path,
        """
        from spec import let


        def _form(q, t):
            inv = let(1 / t)
            return t * q[0], sp.Matrix([[-t * q[1] / 2, -t * q[2] / 2, -t * q[3] / 2]]), sp.Matrix([[q[0] * inv * t]])


        @op(doc="t w.", inputs={"q": Q, "t": S}, outputs={"w": S}, tol=1, tangent_jacobians=True, tangent_form=_form)
        def tw(q, t):
            return t * q[0]
        """,
    )
    res = _generate(path, tmp_path / "out")
    msg = _fails_naming(res, path, "tw", _line_of(path, "@op("), "tangent_form (float64): ZeroDivisionError")
    assert "t=['0.0']" in msg and "Traceback" not in res.stderr
