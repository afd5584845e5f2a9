"""python -m conformance.verify: shipped adapters run, deliberately wrong implementations
over the stdin protocol and the C ABI are caught at the right op and case, and malformed
input (vector files, adapter output) gives one line, exit 2, no traceback."""

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
VECTORS = ROOT / "conformance" / "vectors"


def verify(*args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "conformance.verify", *map(str, args)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def result(tmp_path, *args):
    out = tmp_path / "result.json"
    p = verify(*args, "--json", out)
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode in (0, 1), p.stderr
    doc = json.loads(out.read_text())
    return p, {o["op"]: o for o in doc["ops"]}


def first_case(op, pred):
    """The id of the first case (in file order) of op whose decoded inputs satisfy pred."""
    doc = json.loads((VECTORS / f"{op}.json").read_text())
    for c in doc["cases"]:
        ins = {k: ([float(x) for x in v] if isinstance(v, list) else float(v)) for k, v in c["inputs"].items()}
        if pred(ins):
            return c["id"]
    raise AssertionError(f"no case of {op} matches")


# ------------------------------------------------------------------------ shipped adapters
@pytest.mark.parametrize(
    "adapter, ops",
    [
        ("rowan", ["multiply", "log", "slerp_shortest", "qdot_body"]),
        ("scipy", ["multiply", "to_rotvec", "from_rotvec", "slerp_shortest"]),
        ("numpy-quaternion", ["multiply", "log", "exp", "slerp"]),
        ("eigen", ["multiply", "slerp", "slerp_shortest", "from_matrix"]),
    ],
)
def test_shipped_adapter_runs(tmp_path, adapter, ops):
    if adapter == "eigen" and not Path("/usr/include/eigen3/Eigen/Geometry").exists():
        pytest.fail("Eigen headers missing: apt-get install libeigen3-dev (or `make setup` as root)")
    args = [x for op in ops + ["log" if adapter == "eigen" else "random_uniform"] for x in ("--op", op)]
    p, res = result(tmp_path, "--adapter", adapter, *args)
    # multiply is Hamilton and scalar first everywhere: the mapping must make it pass on unit inputs
    # (scipy normalizes, so non-unit, zero and non-finite quaternions are its own contract)
    mult_fail = [f for f in res["multiply"]["failing_cases"] if not set(f["tags"]) & {"non-unit", "zero", "bad-input"}]
    assert res["multiply"]["status"] in ("pass", "fail") and mult_fail == [], res["multiply"]
    assert res["log" if adapter == "eigen" else "random_uniform"]["status"] == "not provided"
    for op in ops:
        assert res[op]["total"] > 50, (op, res[op])
    assert "not provided" in p.stdout and "worst value eps" in p.stdout


def test_field_note_predictions(tmp_path):
    """rowan's log loses the small angles, Eigen's slerp takes the shortest path."""
    _, rowan = result(tmp_path, "--adapter", "rowan", "--op", "log")
    tags = {t for f in rowan["log"]["failing_cases"] for t in f["tags"]}
    assert rowan["log"]["status"] == "fail" and "small-angle" in tags
    _, eig = result(tmp_path, "--adapter", "eigen", "--op", "slerp", "--op", "slerp_shortest")
    assert eig["slerp"]["status"] == "fail"
    unit_short = [f for f in eig["slerp_shortest"]["failing_cases"] if "non-unit" not in f["tags"]]
    assert len(unit_short) < len(eig["slerp"]["failing_cases"])


# ----------------------------------------------------------- wrong toys: protocol and C ABI
TOY = textwrap.dedent("""
    import json, math, sys
    for line in sys.stdin:
        req = json.loads(line)
        # non-finite inputs arrive as the strings "nan", "inf", "-inf" (see docs/verify.md)
        op = req["op"]
        x = {k: ([float(t) for t in v] if isinstance(v, list) else float(v)) for k, v in req["inputs"].items()}
        if op == "negate":
            out = {"outputs": {"out": [-float(c) for c in x["q"]]}}
        elif op == "norm":
            q = [float(c) for c in x["q"]]
            out = {"outputs": {"out": [math.hypot(*q[:3])]}}   # bug: forgets z
        elif op == "conjugate":
            w, a, b, c = x["q"]
            out = {"outputs": {"out": [w, -a, -b, -c]}, "jacobians": {"d_q": [1,0,0,0, 0,-1,0,0, 0,0,-1,0, 0,0,0,1]}}
        else:
            out = {"not_provided": True}
        print(json.dumps(out), flush=True)
""")


def test_wrong_toy_over_stdin_protocol(tmp_path):
    toy = tmp_path / "toy.py"
    toy.write_text(TOY)
    p, res = result(
        tmp_path,
        "--cmd",
        f"{sys.executable} {toy}",
        "--op",
        "negate",
        "--op",
        "norm",
        "--op",
        "conjugate",
        "--op",
        "log",
    )
    assert p.returncode == 1
    assert res["negate"]["status"] == "pass"
    assert res["log"]["status"] == "not provided"

    # norm without z: fails first where z matters (|z|/|q| > 1e-7 is far beyond 2 eps relative)
    def z_matters(x):
        q = x["q"]
        return all(math.isfinite(c) for c in q) and abs(q[3]) > 1e-7 * max(map(abs, q))

    doc = json.loads((VECTORS / "conjugate.json").read_text())
    order = [c["id"] for c in doc["cases"]]
    assert res["norm"]["status"] == "fail"
    assert res["norm"]["first_failure"]["case"] == first_case("norm", z_matters)
    # conjugate: values right, Jacobian wrong in its last entry (d z'/dz = -1, not 1)
    ff = res["conjugate"]["first_failure"]
    assert res["conjugate"]["status"] == "fail" and ff["what"] == "d_q" and ff["case"] == order[0]
    assert ff["expected"][-1] == -1 and ff["got"][-1] == 1
    assert "norm: " in p.stdout and ff["case"] in p.stdout


WRONG_C = textwrap.dedent("""
    #include <math.h>
    /* p (x) q instead of q (x) p: the composition-order bug of FIELD-NOTES (cmath3d) */
    void qs_multiply(const double q[4], const double p[4], double out[4])
    {
        const double *a = p, *b = q;
        out[0] = a[0]*b[0] - a[1]*b[1] - a[2]*b[2] - a[3]*b[3];
        out[1] = a[0]*b[1] + a[1]*b[0] + a[2]*b[3] - a[3]*b[2];
        out[2] = a[0]*b[2] - a[1]*b[3] + a[2]*b[0] + a[3]*b[1];
        out[3] = a[0]*b[3] + a[1]*b[2] - a[2]*b[1] + a[3]*b[0];
    }
    void qs_conjugate(const double q[4], double out[4])
    {
        out[0] = q[0]; out[1] = -q[1]; out[2] = -q[2]; out[3] = -q[3];
    }
""")


def test_wrong_toy_over_c_abi(tmp_path):
    src = tmp_path / "wrong.c"
    src.write_text(WRONG_C)
    p, res = result(tmp_path, "--c-source", src, "--op", "multiply", "--op", "conjugate", "--op", "exp")
    assert p.returncode == 1
    assert res["conjugate"]["status"] == "pass" and res["exp"]["status"] == "not provided"

    def noncommuting(x):
        q, r = x["q"], x["p"]
        if not all(math.isfinite(c) for c in q + r):
            return False
        cross = [q[2] * r[3] - q[3] * r[2], q[3] * r[1] - q[1] * r[3], q[1] * r[2] - q[2] * r[1]]
        return max(map(abs, cross)) > 1e-8 * max(1.0, max(map(abs, q + r))) ** 2

    assert res["multiply"]["status"] == "fail"
    assert res["multiply"]["first_failure"]["case"] == first_case("multiply", noncommuting)
    assert res["multiply"]["first_failure"]["what"] == "value"


def test_generated_c_passes_over_c_abi(tmp_path):
    """The C ABI path itself is right: the generated library, compiled by verify, conforms."""
    p, res = result(tmp_path, "--c-source", ROOT / "generated/c/quatspec.c", "--op", "slerp", "--op", "log")
    assert p.returncode == 0, p.stdout
    assert res["slerp"]["status"] == "pass" and res["slerp"]["jacobians_provided"]
    assert res["slerp"]["worst_jacobian_eps"] is not None


# ------------------------------------------------------------------------- error paths
def _one_line_error(p, *needles):
    assert p.returncode == 2, (p.returncode, p.stdout[-500:], p.stderr)
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    for n in needles:
        assert n in lines[0], lines[0]


def _vectors_with(tmp_path, name, text):
    d = tmp_path / "vectors"
    d.mkdir()
    (d / f"{name}.json").write_text(text)
    return d


def test_bad_json_vector_file(tmp_path):
    good = (VECTORS / "negate.json").read_text()
    d = _vectors_with(tmp_path, "negate", good[: len(good) // 2])
    p = verify("--adapter", "numpy-quaternion", "--op", "negate", "--vectors", d)
    _one_line_error(p, str(d / "negate.json"), "not valid JSON")


def test_missing_field_in_vector_file(tmp_path):
    doc = json.loads((VECTORS / "negate.json").read_text())
    del doc["cases"][2]["scales"]
    d = _vectors_with(tmp_path, "negate", json.dumps(doc))
    p = verify("--adapter", "numpy-quaternion", "--op", "negate", "--vectors", d)
    _one_line_error(p, str(d / "negate.json"), doc["cases"][2]["id"], "'scales'")


def test_wrong_length_adapter_output(tmp_path):
    toy = tmp_path / "short.py"
    toy.write_text(
        textwrap.dedent("""
        import json, sys
        for i, line in enumerate(sys.stdin):
            q = [float(t) for t in json.loads(line)["inputs"]["q"]]  # "nan" etc. arrive as strings
            out = [q[0], -q[1], -q[2], -q[3]]
            print(json.dumps({"outputs": {"out": out if i < 5 else out[:3]}}), flush=True)
    """)
    )
    doc = json.loads((VECTORS / "conjugate.json").read_text())
    p = verify("--cmd", f"{sys.executable} {toy}", "--op", "conjugate")
    _one_line_error(p, "conjugate", repr(doc["cases"][5]["id"]), "has 3 values, expected 4")


def test_non_json_adapter_output(tmp_path):
    toy = tmp_path / "garbage.py"
    toy.write_text("import sys\nfor line in sys.stdin:\n    print('hello', flush=True)\n")
    doc = json.loads((VECTORS / "conjugate.json").read_text())
    p = verify("--cmd", f"{sys.executable} {toy}", "--op", "conjugate")
    _one_line_error(p, "conjugate", repr(doc["cases"][0]["id"]), "not JSON")


def test_crashing_adapter(tmp_path):
    toy = tmp_path / "crash.py"
    toy.write_text("import sys\nsys.stdin.readline()\nraise SystemExit('boom')\n")
    p = verify("--cmd", f"{sys.executable} {toy}", "--op", "conjugate")
    _one_line_error(p, "conjugate", "boom")


def test_c_source_that_does_not_compile(tmp_path):
    src = tmp_path / "broken.c"
    src.write_text("void qs_negate(const double q[4], double out[4]) { out[0] = ; }\n")
    p = verify("--c-source", src, "--op", "negate")
    _one_line_error(p, str(src), "does not compile")
