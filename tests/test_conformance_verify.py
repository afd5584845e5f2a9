"""python -m conformance.verify: shipped adapters run (each library in a child process),
deliberately wrong implementations over the stdin protocol and the C ABI are caught at the
right op and case (a reversed product as a defect), float32 libraries are judged at float
tolerance, documented conventions are checked as claims, and every way an implementation
or its input can go wrong gives the documented exit status and one line naming it: no
traceback, no hang, no crash of verify itself."""

import json
import math
import os
import pty
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
VECTORS = ROOT / "conformance" / "vectors"
PY = sys.executable


def verify(*args, timeout=300, cwd=ROOT, **kw):
    return subprocess.run(
        [PY, "-m", "conformance.verify", *map(str, args)],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        **kw,
    )


def result(tmp_path, *args, codes=(0, 1)):
    out = tmp_path / "result.json"
    p = verify(*args, "--json", out)
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode in codes, (p.returncode, p.stdout[-1500:], p.stderr)
    doc = json.loads(out.read_text())
    return p, doc, {o["op"]: o for o in doc["ops"]}


def first_case(op, pred, directory=VECTORS):
    """The id of the first case (in file order) of op whose decoded inputs satisfy pred."""
    doc = json.loads((directory / f"{op}.json").read_text())
    for c in doc["cases"]:
        ins = {k: ([float(x) for x in v] if isinstance(v, list) else float(v)) for k, v in c["inputs"].items()}
        if pred(ins):
            return c["id"]
    raise AssertionError(f"no case of {op} matches")


def one_line_error(p, code, *needles):
    assert p.returncode == code, (p.returncode, p.stdout[-500:], p.stderr)
    assert "Traceback" not in p.stderr, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


# ------------------------------------------------------------------------ shipped adapters
SHIPPED = [
    ("rowan", ["multiply", "log", "slerp_shortest", "qdot_body"], "random_uniform"),
    ("scipy", ["multiply", "to_rotvec", "from_rotvec", "slerp_shortest"], "random_uniform"),
    ("numpy-quaternion", ["multiply", "log", "exp", "slerp_shortest"], "slerp"),
    ("pyquaternion", ["multiply", "log", "slerp_shortest", "rotate"], "random_uniform"),
    ("transforms3d", ["multiply", "log", "rotate", "from_matrix"], "random_uniform"),
    ("pytransform3d", ["multiply", "slerp", "to_rotvec", "from_matrix"], "random_uniform"),
    ("jaxlie", ["multiply", "rotate", "to_rotvec"], "log"),
    ("eigen", ["multiply", "slerp_shortest", "from_matrix"], "slerp"),
]


@pytest.mark.parametrize("adapter, ops, absent", SHIPPED, ids=[s[0] for s in SHIPPED])
def test_shipped_adapter_runs(tmp_path, adapter, ops, absent):
    if adapter == "eigen" and not Path("/usr/include/eigen3/Eigen/Geometry").exists():
        pytest.fail("Eigen headers missing: apt-get install libeigen3-dev (or `make setup` as root)")
    args = [x for op in ops + [absent] for x in ("--op", op)]
    p, doc, res = result(tmp_path, "--adapter", adapter, *args)
    # multiply is Hamilton and scalar first everywhere: the mapping must make it pass on ordinary inputs
    assert res["multiply"]["categories"]["ordinary"]["failed"] == 0, res["multiply"]["failing_cases"][:2]
    assert res[absent]["status"] == "not provided"
    for op in ops:
        assert res[op]["total"] > 50, (op, res[op])
    assert "not provided" in p.stdout and "ordinary" in p.stdout and doc["precision"] == "float64"


def test_jaxlie_jacobians_are_checked(tmp_path):
    _, _, res = result(tmp_path, "--adapter", "jaxlie", "--op", "multiply")
    m = res["multiply"]["categories"]["ordinary"]
    assert res["multiply"]["jacobians_provided"] and m["failed"] == 0
    assert m["worst_jacobian_eps"] is not None and m["worst_jacobian_eps"] <= 4


def test_field_note_predictions(tmp_path):
    """rowan's log loses the small angles (a DEFECT); Eigen's only slerp takes the shortest
    path, so it is mapped to slerp_shortest, where it passes every ordinary case inside its
    contract (t in [0, 1], unit inputs), and literal slerp is not provided."""
    _, _, rowan = result(tmp_path, "--adapter", "rowan", "--op", "log")
    tags = {t for f in rowan["log"]["failing_cases"] for t in f["tags"]}
    assert rowan["log"]["status"] == "fail" and rowan["log"]["defect"] and "small-angle" in tags
    _, _, eig = result(tmp_path, "--adapter", "eigen", "--op", "slerp", "--op", "slerp_shortest")
    assert eig["slerp"]["status"] == "not provided"
    shortest = eig["slerp_shortest"]
    assert shortest["categories"]["ordinary"]["failed"] == 0 and shortest["outside_contract"] > 0


def test_rowan_derivative_code_and_docs_disagree(tmp_path):
    """rowan.calculus.derivative's docstring says qdot = 1/2 v q (world frame); the code
    computes 1/2 q v (body frame): the claim check must say so; integrate agrees."""
    p, doc, _ = result(tmp_path, "--adapter", "rowan", "--op", "multiply")
    claims = {c["function"]: c for c in doc["claims"]}
    d = claims["rowan.calculus.derivative"]
    assert d["documented"] == "world" and d["code"] == "body" and d["agrees"] is False
    assert claims["rowan.calculus.integrate"]["agrees"] is True
    assert "rowan.calculus.derivative" in p.stdout and "CODE AND DOCUMENTATION DISAGREE" in p.stdout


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
    ops = [x for op in ("negate", "norm", "conjugate", "log") for x in ("--op", op)]
    p, _, res = result(tmp_path, "--cmd", f"{PY} {toy}", *ops)
    assert p.returncode == 1
    assert res["negate"]["status"] == "pass"
    assert res["log"]["status"] == "not provided"

    # norm without z: fails first where z matters (|z|/|q| > 1e-7 is far beyond 2 eps relative)
    def z_matters(x):
        q = x["q"]
        return all(math.isfinite(c) for c in q) and abs(q[3]) > 1e-7 * max(map(abs, q))

    doc = json.loads((VECTORS / "conjugate.json").read_text())
    order = [c["id"] for c in doc["cases"]]
    assert res["norm"]["status"] == "fail" and res["norm"]["defect"]
    assert res["norm"]["first_failure"]["case"] == first_case("norm", z_matters)
    # conjugate: values right, Jacobian wrong in its last entry (d z'/dz = -1, not 1)
    ff = res["conjugate"]["first_failure"]
    assert res["conjugate"]["status"] == "fail" and ff["what"] == "d_q" and ff["case"] == order[0]
    assert ff["expected"][-1] == -1 and ff["got"][-1] == 1
    assert "norm: DEFECT" in p.stdout and ff["case"] in p.stdout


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


def noncommuting(x):
    q, r = x["q"], x["p"]
    if not all(math.isfinite(c) for c in q + r):
        return False
    cross = [q[2] * r[3] - q[3] * r[2], q[3] * r[1] - q[1] * r[3], q[1] * r[2] - q[2] * r[1]]
    return max(map(abs, cross)) > 1e-8 * max(1.0, max(map(abs, q + r))) ** 2


def test_wrong_toy_over_c_abi(tmp_path):
    src = tmp_path / "wrong.c"
    src.write_text(WRONG_C)
    p, _, res = result(tmp_path, "--c-source", src, "--op", "multiply", "--op", "conjugate", "--op", "exp")
    assert p.returncode == 1
    assert res["conjugate"]["status"] == "pass" and res["exp"]["status"] == "not provided"
    assert res["multiply"]["status"] == "fail" and res["multiply"]["defect"]
    assert res["multiply"]["first_failure"]["case"] == first_case("multiply", noncommuting)
    assert res["multiply"]["first_failure"]["what"] == "value"
    assert "multiply: DEFECT" in p.stdout


def test_generated_c_passes_over_c_abi(tmp_path):
    """The C ABI path itself is right: the generated library, compiled by verify, conforms,
    its tangent functions too (a tangent document names its function, which verify's worker
    calls: the header it is sent carries the name).  (--cflags -O0: verify's own -O2 compile
    of all 2.7 MB takes 20 s for the ops looked at; what is checked is the path through
    verify, and the C conforms at every level.)"""
    ops = ("slerp", "log", "to_rotvec_tangent")
    args = ("--c-source", ROOT / "generated/c/quatspec.c", "--cflags", "-O0", *[x for op in ops for x in ("--op", op)])
    p, _, res = result(tmp_path, *args)
    assert p.returncode == 0, p.stdout
    for op in ("slerp", "to_rotvec_tangent"):
        assert res[op]["status"] == "pass" and res[op]["jacobians_provided"], res[op]
        assert res[op]["worst_jacobian_eps"] is not None


def test_show_lists_the_largest_errors_ordinary_first(tmp_path):
    src = tmp_path / "wrong.c"
    src.write_text(WRONG_C)
    p, _, res = result(tmp_path, "--c-source", src, "--op", "multiply", "--show", "3")
    assert p.stdout.count("      expected ") == 3
    cases = res["multiply"]["failing_cases"]  # all of them in --json, ordinary first, largest first
    assert len(cases) == len([c for c in cases if c["error_eps"] is not None]) > 3
    cats = [c["category"] for c in cases]
    assert cats == sorted(cats, key=["ordinary", "non-unit", "bad-input"].index)
    ordinary = [c["error_eps"] for c in cases if c["category"] == "ordinary"]
    assert ordinary == sorted(ordinary, reverse=True)


def test_tags_and_exclude_tags_select_cases(tmp_path):
    src = tmp_path / "wrong.c"
    src.write_text(WRONG_C)
    _, _, only = result(tmp_path, "--c-source", src, "--op", "conjugate", "--tags", "small-angle,near-pi")
    doc = json.loads((VECTORS / "conjugate.json").read_text())
    want = [c for c in doc["cases"] if {"small-angle", "near-pi"} & set(c["tags"])]
    assert only["conjugate"]["total"] == len(want) > 10
    _, _, rest = result(tmp_path, "--c-source", src, "--op", "conjugate", "--exclude-tags", "bad-input")
    assert rest["conjugate"]["total"] == len([c for c in doc["cases"] if "bad-input" not in c["tags"]])
    assert rest["conjugate"]["categories"]["bad-input"]["total"] == 0


# ----------------------------------------------------------------------------- float32
F32_TOY = textwrap.dedent("""
    import json, sys
    import numpy as np
    f = np.float32
    for line in sys.stdin:
        req = json.loads(line)
        q = np.array([float(t) for t in req["inputs"]["q"]], dtype=f)
        if req["op"] == "normalize":
            out = q / np.sqrt(np.sum(q * q, dtype=f), dtype=f)   # float32 arithmetic throughout
            print(json.dumps({"outputs": {"out": [float(x) for x in out]}}), flush=True)
        else:
            print(json.dumps({"not_provided": True}), flush=True)
""")


def test_float32_implementation_passes_at_float_tolerance_only(tmp_path):
    """A float32 implementation fails float64 at ~1e8 eps on every ordinary case, and passes
    the float32 set (its own inputs, rounded) within the op's tolerance in float eps."""
    toy = tmp_path / "f32.py"
    toy.write_text(F32_TOY)
    _, _, d64 = result(tmp_path, "--cmd", f"{PY} {toy}", "--op", "normalize", "--exclude-tags", "bad-input,non-unit")
    o64 = d64["normalize"]["categories"]["ordinary"]
    assert d64["normalize"]["status"] == "fail" and o64["failed"] > 2 * o64["passed"]  # only exactly-float inputs pass
    assert d64["normalize"]["worst_value_eps"] > 1e6
    p, doc, d32 = result(
        tmp_path,
        "--cmd",
        f"{PY} {toy}",
        "--op",
        "normalize",
        "--precision",
        "float32",
        "--exclude-tags",
        "bad-input,non-unit",
    )
    assert doc["precision"] == "float32" and d32["normalize"]["status"] == "pass", d32["normalize"]["failing_cases"][:2]
    assert d32["normalize"]["out_of_range"] > 0 and "out of range for float32" in p.stdout
    assert all("not representable" in c["reason"] for c in d32["normalize"]["out_of_range_cases"])


def test_float32_walkthrough_runs_as_written(tmp_path):
    """docs/verify.md's float32 walk-through: its C file is docs/examples/quatf.c, its command
    runs from the repository root as printed, and its output shows a reversed multiply as a
    defect and the correct ops passing at float tolerance."""
    text = (ROOT / "docs/verify.md").read_text()
    source = (ROOT / "docs/examples/quatf.c").read_text()
    assert source.strip() in text, "docs/verify.md must show docs/examples/quatf.c verbatim"
    start = text.index("<!-- float32 walk-through -->")
    block = text[text.index("```sh", start) + len("```sh") : text.index("```", text.index("```sh", start) + 5)]
    cmd = next(line[2:] for line in block.splitlines() if line.startswith("$ "))
    assert "--precision float32" in cmd and "docs/examples/quatf.c" in cmd
    p = subprocess.run(cmd.replace(".venv/bin/python", PY), shell=True, cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 1, p.stderr
    rows = {
        line.split()[0]: line.split()[2]
        for line in p.stdout.splitlines()
        if line[:1].isalpha() and len(line.split()) > 2
    }
    assert rows["multiply"] == "DEFECT" and rows["conjugate"] == "pass" and rows["dot"] == "pass"
    assert "multiply: DEFECT" in p.stdout
    for line in p.stdout.splitlines()[2:7]:  # the printed table is the real one
        assert line in block, line


# ------------------------------------------------------------------- robustness: exit 2
CRASH_C = "void qs_negate(const double q[4], double out[4]) { if (q[0] > 0.5) *(volatile int *)0 = 1; out[0] = -q[0]; out[1] = -q[1]; out[2] = -q[2]; out[3] = -q[3]; }\n"
LOOP_C = "void qs_negate(const double q[4], double out[4]) { volatile int x = 1; if (q[0] > 0.5) while (x) { } out[0] = -q[0]; out[1] = -q[1]; out[2] = -q[2]; out[3] = -q[3]; }\n"


def test_c_source_that_crashes_names_op_case_and_signal(tmp_path):
    src = tmp_path / "crash.c"
    src.write_text(CRASH_C)
    p = verify("--c-source", src, "--op", "negate")
    case = first_case("negate", lambda x: x["q"][0] > 0.5)
    # a failing case, not the end of the run (tests/test_verify_runs.py has the rest)
    assert p.returncode == 1 and "Traceback" not in p.stderr, (p.returncode, p.stderr)
    first = p.stderr.splitlines()[0]
    assert str(src) in first and f"negate, case {case!r}: crashed (SIGSEGV" in first, first
    assert "negate" in p.stdout and "FAIL" in p.stdout


def test_c_source_that_hangs_times_out(tmp_path):
    src = tmp_path / "loop.c"
    src.write_text(LOOP_C)
    p = verify("--c-source", src, "--op", "negate", "--timeout", "1", timeout=60)
    case = first_case("negate", lambda x: x["q"][0] > 0.5)
    assert p.returncode == 1 and "Traceback" not in p.stderr, (p.returncode, p.stderr)
    first = p.stderr.splitlines()[0]
    assert str(src) in first and f"negate, case {case!r}: hung (no answer within 1 s)" in first, first
    assert "negate" in p.stdout and "FAIL" in p.stdout


def test_cmd_that_never_answers_times_out(tmp_path):
    toy = tmp_path / "silent.py"
    toy.write_text("import sys, time\nsys.stdin.readline()\ntime.sleep(600)\n")
    doc = json.loads((VECTORS / "conjugate.json").read_text())
    p = verify("--cmd", f"{PY} {toy}", "--op", "conjugate", "--timeout", "1", timeout=60)
    assert p.returncode == 1 and "Traceback" not in p.stderr, (p.returncode, p.stderr)
    first = p.stderr.splitlines()[0]
    assert f"conjugate, case {doc['cases'][0]['id']!r}: hung (no answer within 1 s)" in first, first
    assert "not run after 3 crashes or hangs" in p.stderr  # then given up, not 10 s per case


def test_cmd_that_exits_nonzero_after_answering_is_an_error(tmp_path):
    toy = tmp_path / "exit1.py"
    toy.write_text(
        "import json, sys\nfor line in sys.stdin:\n    q = json.loads(line)['inputs']['q']\n"
        "    print(json.dumps({'outputs': {'out': [q[0], '-' + str(q[1]) if isinstance(q[1], str) else -q[1],"
        " -q[2] if not isinstance(q[2], str) else q[2], -q[3] if not isinstance(q[3], str) else q[3]]}}), flush=True)\n"
        "sys.exit(1)\n"
    )
    p = verify("--cmd", f"{PY} {toy}", "--op", "conjugate")
    one_line_error(p, 2, "conjugate", "exited with status 1 after answering")


def test_wrong_signature_is_a_compile_error_naming_the_function(tmp_path):
    src = tmp_path / "sig.c"
    src.write_text("void qs_multiply(const double *q, double *out) { out[0] = q[0]; }\n")
    p = verify("--c-source", src, "--op", "multiply")
    one_line_error(p, 2, str(src), "does not compile", "qs_multiply")


def test_wrong_tangent_signature_is_a_compile_error_naming_the_function(tmp_path):
    """A tangent document (to_rotvec_tangent) is one function, qs_to_rotvec_with_tangent_jacobians,
    whose prototype verify declares as generated/c/quatspec.h does (it once declared
    qs_to_rotvec_tangent[_with_jacobians], which no one defines, and not this one)."""
    src = tmp_path / "sigt.c"
    src.write_text("void qs_to_rotvec_with_tangent_jacobians(const double *q, double *out) { out[0] = q[0]; }\n")
    p = verify("--c-source", src, "--op", "to_rotvec_tangent")
    one_line_error(p, 2, str(src), "does not compile", "qs_to_rotvec_with_tangent_jacobians")


def test_float_signature_under_the_double_name_is_a_compile_error(tmp_path):
    src = tmp_path / "sigf.c"
    src.write_text("void qs_conjugate(const float q[4], float out[4]) { out[0] = q[0]; }\n")
    p = verify("--c-source", src, "--op", "conjugate", "--precision", "float32")
    one_line_error(p, 2, "does not compile", "qs_conjugate")


def test_c_source_that_does_not_compile(tmp_path):
    src = tmp_path / "broken.c"
    src.write_text("void qs_negate(const double q[4], double out[4]) { out[0] = ; }\n")
    one_line_error(verify("--c-source", src, "--op", "negate"), 2, str(src), "does not compile")


def test_cflags_with_a_separate_value_are_accepted(tmp_path):
    inc = tmp_path / "my include"
    inc.mkdir()
    (inc / "neg.h").write_text("#define NEG(x) (-(x))\n")
    src = tmp_path / "neg.c"
    src.write_text(
        '#include "neg.h"\nvoid qs_negate(const double q[4], double out[4]) '
        "{ out[0] = NEG(q[0]); out[1] = NEG(q[1]); out[2] = NEG(q[2]); out[3] = NEG(q[3]); }\n"
    )
    p = verify("--c-source", src, "--cflags", f"-I '{inc}' -O1", "--op", "negate")
    assert p.returncode == 0, p.stderr


def test_unknown_adapter_is_a_usage_error():
    one_line_error(verify("--adapter", "glm"), 2, "unknown adapter 'glm'", "rowan")


def test_adapter_that_is_not_installed_is_a_usage_error():
    code = (
        "import sys; import conformance.libraries.rowan as r; r.Rowan.module = 'not_a_module'; "
        "from conformance.verify import main; sys.exit(main(['--adapter', 'rowan', '--op', 'log']))"
    )
    p = subprocess.run([PY, "-c", code], cwd=ROOT, capture_output=True, text=True)
    one_line_error(p, 2, "rowan is not installed", "pip install rowan")


def test_usage_errors_exit_2_without_traceback(tmp_path):
    one_line_error(verify("--op", "log"), 2, "give exactly one of")
    one_line_error(verify("--adapter", "rowan", "--op", "no_such_op"), 2, "unknown operation 'no_such_op'")
    one_line_error(verify("--adapter", "rowan", "--precision", "float16"), 2, "invalid choice")
    for seconds in ("0", "-1", "nan", "inf", "soon"):
        one_line_error(verify("--adapter", "rowan", "--timeout", seconds), 2, "--timeout", "positive number of seconds")
    one_line_error(verify("--c-source", tmp_path / "missing.c"), 2, "no such C source file")
    one_line_error(verify("--cmd", "/no/such/program", "--op", "log"), 2, "cannot run '/no/such/program'")
    src = tmp_path / "none.c"
    src.write_text("int unrelated(void) { return 0; }\n")
    one_line_error(verify("--c-source", src, "--op", "log"), 2, "provides none of the 1 operation(s)")


def test_one_verify_error_class_under_python_m():
    """python -m loads conformance.verify once (a package with __main__): the error classes
    the adapters raise are the ones the CLI catches."""
    code = "import runpy, sys; sys.argv = ['verify', '--adapter', 'glm']; runpy.run_module('conformance.verify', run_name='__main__')"
    p = subprocess.run([PY, "-c", code], cwd=ROOT, capture_output=True, text=True)
    one_line_error(p, 2, "unknown adapter")


def test_broken_pipe_keeps_the_json_and_shows_no_traceback(tmp_path):
    out = tmp_path / "r.json"
    src = tmp_path / "wrong.c"
    src.write_text(WRONG_C)
    p = subprocess.Popen(
        [PY, "-m", "conformance.verify", "--c-source", str(src), "--op", "multiply", "--json", str(out)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    p.stdout.readline()  # like `| head -1`
    p.stdout.close()
    err = p.stderr.read()
    p.stderr.close()
    rc = p.wait(timeout=120)
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    assert rc == 1  # the verdict stands
    assert json.loads(out.read_text())["ops"][0]["status"] == "fail"  # written before the table


def test_progress_line_per_op_on_a_terminal():
    master, slave = pty.openpty()
    p = subprocess.run(
        [
            PY,
            "-m",
            "conformance.verify",
            "--c-source",
            "docs/examples/quatf.c",
            "--precision",
            "float32",
            "--op",
            "dot",
            "--op",
            "conjugate",
        ],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=slave,
        timeout=120,
    )
    os.close(slave)
    seen = b""
    try:
        while True:
            chunk = os.read(master, 4096)
            if not chunk:
                break
            seen += chunk
    except OSError:
        pass
    os.close(master)
    assert p.returncode in (0, 1)
    assert b"[1/2] conjugate" in seen and b"[2/2] dot" in seen
    assert b"[1/2]" not in p.stdout  # progress goes to the terminal only, never into the table


def test_no_progress_when_not_a_terminal(tmp_path):
    p = verify("--c-source", "docs/examples/quatf.c", "--precision", "float32", "--op", "dot")
    assert p.returncode == 0 and p.stderr == ""


# --------------------------------------------------------------- vector files given by the user
def _vectors_with(tmp_path, name, text, extra=()):
    d = tmp_path / "vectors"
    d.mkdir()
    (d / f"{name}.json").write_text(text)
    for n in extra:
        (d / f"{n}.json").write_text((VECTORS / f"{n}.json").read_text())
    return d


def test_bad_json_vector_file(tmp_path):
    good = (VECTORS / "negate.json").read_text()
    d = _vectors_with(tmp_path, "negate", good[: len(good) // 2])
    p = verify("--adapter", "numpy-quaternion", "--op", "negate", "--vectors", d)
    one_line_error(p, 2, str(d / "negate.json"), "not valid JSON")


def test_missing_field_in_vector_file(tmp_path):
    doc = json.loads((VECTORS / "negate.json").read_text())
    del doc["cases"][2]["scales"]
    d = _vectors_with(tmp_path, "negate", json.dumps(doc))
    p = verify("--adapter", "numpy-quaternion", "--op", "negate", "--vectors", d)
    one_line_error(p, 2, str(d / "negate.json"), doc["cases"][2]["id"], "'scales'")


def test_vector_file_for_another_op(tmp_path):
    d = _vectors_with(tmp_path, "negate", (VECTORS / "conjugate.json").read_text())
    p = verify("--adapter", "numpy-quaternion", "--op", "negate", "--vectors", d)
    one_line_error(p, 2, str(d / "negate.json"), "is for operation 'conjugate', not 'negate'")


def test_duplicate_case_ids_in_vector_file(tmp_path):
    doc = json.loads((VECTORS / "negate.json").read_text())
    doc["cases"][7]["id"] = doc["cases"][3]["id"]
    d = _vectors_with(tmp_path, "negate", json.dumps(doc))
    p = verify("--adapter", "numpy-quaternion", "--op", "negate", "--vectors", d)
    one_line_error(p, 2, str(d / "negate.json"), repr(doc["cases"][3]["id"]), "used by an earlier case")


def test_shipped_vectors_are_not_validated_on_every_run_user_vectors_once(tmp_path):
    """The checked-in set is validated by tests/test_conformance_schema.py; a --vectors DIR
    given by the user is validated, each file once."""
    count = tmp_path / "count"
    code = (
        "import sys; import conformance.schema as s; real = s.check_doc\n"
        "def counted(*a, **k):\n    open(sys.argv[1], 'a').write('x'); return real(*a, **k)\n"
        "s.check_doc = counted\nfrom conformance.verify import main\n"
        "sys.exit(main(sys.argv[2:]))\n"
    )
    base = ["--c-source", "docs/examples/quatf.c", "--precision", "float32", "--op", "conjugate", "--op", "dot"]
    p = subprocess.run([PY, "-c", code, str(count), *base], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert not count.exists()
    d = tmp_path / "v"
    (d / "float32").mkdir(parents=True)
    for n in ("conjugate", "dot"):
        (d / "float32" / f"{n}.json").write_text((VECTORS / "float32" / f"{n}.json").read_text())
    p = subprocess.run(
        [PY, "-c", code, str(count), *base, "--vectors", str(d)], cwd=ROOT, capture_output=True, text=True
    )
    assert p.returncode == 0, p.stderr
    assert count.read_text() == "xx"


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
    p = verify("--cmd", f"{PY} {toy}", "--op", "conjugate")
    one_line_error(p, 2, "conjugate", repr(doc["cases"][5]["id"]), "has 3 values, expected 4")


def test_non_json_adapter_output(tmp_path):
    toy = tmp_path / "garbage.py"
    toy.write_text("import sys\nfor line in sys.stdin:\n    print('hello', flush=True)\n")
    doc = json.loads((VECTORS / "conjugate.json").read_text())
    p = verify("--cmd", f"{PY} {toy}", "--op", "conjugate")
    one_line_error(p, 2, "conjugate", repr(doc["cases"][0]["id"]), "not JSON")


def test_crashing_adapter(tmp_path):
    toy = tmp_path / "crash.py"
    toy.write_text("import sys\nsys.stdin.readline()\nraise SystemExit('boom')\n")
    p = verify("--cmd", f"{PY} {toy}", "--op", "conjugate")
    assert p.returncode == 1 and "Traceback" not in p.stderr, (p.returncode, p.stderr)
    first = p.stderr.splitlines()[0]
    assert "conjugate, case" in first and "crashed (exit status 1: boom)" in first, first


def test_exit_status_0_when_every_provided_op_passes():
    p = verify("--c-source", "docs/examples/quatf.c", "--precision", "float32", "--op", "dot", "--op", "log")
    assert p.returncode == 0, p.stdout + p.stderr
    assert "1 pass, 0 fail" in p.stdout and "1 not provided" in p.stdout


# ------------------------------------------------------------- installable: vectors alone
def test_verify_runs_without_the_spec_sympy_mpmath_or_the_generator(tmp_path):
    """What a wheel holds: the conformance package with its vectors, nothing else of the
    repository; sympy, mpmath, spec and generator made unimportable in verify and its worker."""
    import shutil

    pkg = tmp_path / "site" / "conformance"
    shutil.copytree(ROOT / "conformance", pkg, ignore=shutil.ignore_patterns("__pycache__", "c_runner"))
    (tmp_path / "site" / "sitecustomize.py").write_text(
        "import sys\nfor m in ('spec', 'sympy', 'mpmath', 'generator'):\n    sys.modules[m] = None\n"
    )
    src = tmp_path / "wrong.c"
    src.write_text(WRONG_C)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(tmp_path / "site")
    out = tmp_path / "r.json"
    p = subprocess.run(
        [
            PY,
            "-m",
            "conformance.verify",
            "--c-source",
            str(src),
            "--op",
            "multiply",
            "--op",
            "conjugate",
            "--json",
            str(out),
        ],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
    )
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr
    ops = {o["op"]: o["status"] for o in json.loads(out.read_text())["ops"]}
    assert ops == {"multiply": "fail", "conjugate": "pass"}
    q = subprocess.run([PY, "-c", "import sympy"], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert q.returncode != 0  # the blocker works


def test_report_lists_a_failing_jacobian_with_unstated_entries():
    """A failing Jacobian may hold None (unstated) and NONFINITE entries (the protocol allows
    both); the report's line for it once raised TypeError formatting them with %.17g."""
    from conformance import judge
    from conformance.verify.report import _failure

    f = judge.CaseVerdict("q=1", ["ordinary"], "ordinary", "fail", {"q": [1.0, 0.0, 0.0, 0.0]})
    f.what, f.error, f.expected, f.got = "d_q", math.inf, [1.0, 0.5], [None, judge.NONFINITE]
    line = _failure(f)
    assert line.endswith("expected [1, 0.5]; got [None, NONFINITE].") and "(d_q, inf eps)" in line, line
