"""quatspec-verify never loses a run and is quick: a case that hangs or crashes (a --cmd
program, a --c-source file) is a failing case named with its id, the run goes on and the
table, --json and --junit are complete; a --cmd program is asked once which ops it
provides, so a 6-op program without --op starts 7 processes, not 110; --help lists each
option once under `usage: quatspec-verify`; an unknown --op suggests the close name;
--list-ops; --junit is well-formed JUnit XML, one test per op."""

import json
import re
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VECTORS = ROOT / "conformance" / "vectors"
PY = sys.executable


def verify(*args, timeout=300):
    return subprocess.run(
        [PY, "-m", "conformance.verify", *map(str, args)], cwd=ROOT, capture_output=True, text=True, timeout=timeout
    )


def all_ops():
    p = verify("--list-ops")
    assert p.returncode == 0, p.stderr
    return p.stdout.split()


def cases(op):
    return json.loads((VECTORS / f"{op}.json").read_text())["cases"]


def table_rows(stdout):
    """{op: status} of the printed table."""
    rows = {}
    lines = stdout.splitlines()
    start = next(i for i, ln in enumerate(lines) if ln.startswith("op ")) + 2
    for ln in lines[start:]:
        if not ln.strip():
            break
        parts = re.split(r"\s{2,}", ln.strip())
        rows[parts[0]] = parts[2]
    return rows


def run_json(tmp_path, *args, timeout=300):
    out = tmp_path / "result.json"
    p = verify(*args, "--json", out, timeout=timeout)
    assert "Traceback" not in p.stderr, p.stderr
    doc = json.loads(out.read_text())
    return p, doc, {o["op"]: o for o in doc["ops"]}


# A protocol program: negate and conjugate right, every other op not provided; on one case
# of negate (argv[2]) it hangs forever (argv[1] "hang"), kills itself with SIGSEGV ("segv")
# or exits with status 139 ("exit"), after flushing every earlier answer.
MISBEHAVING = textwrap.dedent("""
    import json, os, signal, sys, time
    mode, target = sys.argv[1], sys.argv[2]
    for line in sys.stdin:
        req = json.loads(line)
        op = req["op"]
        if op == "negate" and req["case"] == target:
            if mode == "hang":
                time.sleep(600)
            elif mode == "segv":
                os.kill(os.getpid(), signal.SIGSEGV)
            else:
                os._exit(139)
        if op in ("negate", "conjugate"):
            q = [float(t) for t in req["inputs"]["q"]]
            out = [-c for c in q] if op == "negate" else [q[0], -q[1], -q[2], -q[3]]
            print(json.dumps({"outputs": {"out": out}}), flush=True)
        else:
            print(json.dumps({"not_provided": True}), flush=True)
""")
OPS = ["negate", "conjugate", "norm", "log"]


def assert_one_incident(p, doc, res, op, case_id, kind, needle):
    """Exit 1, the table and the JSON complete, ``op`` failing at ``case_id`` alone (marked
    ``kind``), every other op judged as if nothing had happened."""
    assert p.returncode == 1, (p.returncode, p.stdout[-800:], p.stderr)
    rows = table_rows(p.stdout)
    assert set(rows) == set(OPS), rows
    assert rows["negate"] == "FAIL" and rows["conjugate"] == "pass", rows
    assert rows["norm"] == rows["log"] == "not provided", rows
    assert re.search(r"^\d+ pass, \d+ fail .* not provided", p.stdout, re.M), p.stdout[-400:]
    assert set(res) == set(OPS)
    n = res[op]
    assert [f["case"] for f in n["failing_cases"]] == [case_id], n["failing_cases"][:3]
    assert n["failing_cases"][0]["got"].startswith(f"error: {kind}:"), n["failing_cases"][0]
    assert n["passed"] == n["total"] - n["out_of_range"] - 1  # every other case was sent and passed
    assert res["conjugate"]["status"] == "pass" and res["conjugate"]["passed"] > 50
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, p.stderr
    assert f"{op}, case {case_id!r}" in lines[0] and needle in lines[0], lines[0]


def test_cmd_that_hangs_on_one_case_is_marked_and_the_run_goes_on(tmp_path):
    toy = tmp_path / "bad.py"
    toy.write_text(MISBEHAVING)
    target = cases("negate")[7]["id"]
    args = [x for op in OPS for x in ("--op", op)]
    start = time.monotonic()
    p, doc, res = run_json(tmp_path, "--cmd", f"{PY} {toy} hang {target}", "--timeout", "1", *args, timeout=120)
    assert time.monotonic() - start < 60
    assert_one_incident(p, doc, res, "negate", target, "hang", "hung (no answer within 1 s)")


def test_cmd_that_crashes_on_one_case_is_marked_and_the_run_goes_on(tmp_path):
    toy = tmp_path / "bad.py"
    toy.write_text(MISBEHAVING)
    target = cases("negate")[11]["id"]
    args = [x for op in OPS for x in ("--op", op)]
    p, doc, res = run_json(tmp_path, "--cmd", f"{PY} {toy} segv {target}", *args)
    assert_one_incident(p, doc, res, "negate", target, "crash", "crashed (SIGSEGV, signal 11")
    p, doc, res = run_json(tmp_path, "--cmd", f"{PY} {toy} exit {target}", *args)
    assert_one_incident(p, doc, res, "negate", target, "crash", "crashed (exit status 139")


def test_c_source_that_segfaults_on_one_case_is_marked_and_the_run_goes_on(tmp_path):
    """verify's own worker (a whole-run process) is restarted after the crash and serves
    the rest of negate and the other ops."""
    q0 = [float(c["inputs"]["q"][0]) for c in cases("negate")]
    k = next(i for i, x in enumerate(q0) if i > 3 and x not in (0.0, 1.0, -1.0) and q0.count(x) == 1)
    target = cases("negate")[k]["id"]
    src = tmp_path / "segv.c"
    src.write_text(
        f"void qs_negate(const double q[4], double out[4]) {{ if (q[0] == {q0[k]!r}) *(volatile int *)0 = 1;"
        " out[0] = -q[0]; out[1] = -q[1]; out[2] = -q[2]; out[3] = -q[3]; }\n"
        "void qs_conjugate(const double q[4], double out[4]) { out[0] = q[0]; out[1] = -q[1]; out[2] = -q[2];"
        " out[3] = -q[3]; }\n"
    )
    args = [x for op in OPS for x in ("--op", op)]
    p, doc, res = run_json(tmp_path, "--c-source", src, *args)
    assert_one_incident(p, doc, res, "negate", target, "crash", "crashed (SIGSEGV, signal 11")


def test_an_op_that_keeps_crashing_is_given_up_after_three_and_counts_as_failed(tmp_path):
    toy = tmp_path / "always.py"
    toy.write_text(
        "import json, os, sys\nfor line in sys.stdin:\n    req = json.loads(line)\n"
        "    if req['op'] == 'negate':\n        os._exit(3)\n"
        "    q = [float(t) for t in req['inputs']['q']] if req['op'] == 'conjugate' else None\n"
        "    print(json.dumps({'outputs': {'out': [q[0], -q[1], -q[2], -q[3]]}} if q else {'not_provided': True}),"
        " flush=True)\n"
    )
    p, doc, res = run_json(tmp_path, "--cmd", f"{PY} {toy}", "--op", "negate", "--op", "conjugate", "--op", "log")
    assert p.returncode == 1, p.stderr
    n = res["negate"]
    assert n["status"] == "fail" and n["passed"] == 0
    got = [f["got"] for f in n["failing_cases"]]
    assert sum(g.startswith("error: crash: exit status 3") for g in got) == 3, got[:5]
    assert sum("not run" in g for g in got) == len(got) - 3
    assert res["conjugate"]["status"] == "pass" and res["log"]["status"] == "not provided"
    assert "not run after 3 crashes or hangs" in p.stderr, p.stderr


# A protocol program with a start-up cost (as a program importing NumPy or a JIT has) that
# provides 6 ops; each start is appended to a file.  One process per op of the 110 would
# take more than 110 s.
SIX_OPS = textwrap.dedent("""
    import json, math, sys, time
    with open(sys.argv[1], "a") as f:
        f.write("x")
    time.sleep(1.0)
    def floats(v):
        return [float(t) for t in v]
    for line in sys.stdin:
        req = json.loads(line)
        op, x = req["op"], {k: floats(v) for k, v in req["inputs"].items() if isinstance(v, list)}
        if op == "negate":
            out = [-c for c in x["q"]]
        elif op == "conjugate":
            out = [x["q"][0], -x["q"][1], -x["q"][2], -x["q"][3]]
        elif op == "norm":
            out = [math.sqrt(sum(c * c for c in x["q"]))]
        elif op == "dot":
            out = [sum(a * b for a, b in zip(x["q"], x["p"]))]
        elif op == "add":
            out = [a + b for a, b in zip(x["q"], x["p"])]
        elif op == "multiply":
            (a0, a1, a2, a3), (b0, b1, b2, b3) = x["q"], x["p"]
            out = [a0*b0 - a1*b1 - a2*b2 - a3*b3, a0*b1 + a1*b0 + a2*b3 - a3*b2,
                   a0*b2 - a1*b3 + a2*b0 + a3*b1, a0*b3 + a1*b2 - a2*b1 + a3*b0]
        else:
            print(json.dumps({"not_provided": True}), flush=True)
            continue
        print(json.dumps({"outputs": {"out": out}}), flush=True)
""")
SIX = {"negate", "conjugate", "norm", "dot", "add", "multiply"}


def test_six_op_cmd_program_without_op_is_quick(tmp_path):
    toy = tmp_path / "six.py"
    toy.write_text(SIX_OPS)
    starts = tmp_path / "starts"
    start = time.monotonic()
    p, doc, res = run_json(tmp_path, "--cmd", f"{PY} {toy} {starts}", timeout=600)
    took = time.monotonic() - start
    assert p.returncode in (0, 1), p.stderr
    assert took < 60, f"the 6-op run took {took:.1f} s"
    judged = {op for op, r in res.items() if r["status"] != "not provided"}
    assert judged == SIX, judged
    assert set(res) == set(all_ops()) and len(res) - len(SIX) == sum(
        r["status"] == "not provided" for r in res.values()
    )
    for op in SIX:
        assert res[op]["passed"] > 50, (op, res[op]["failing_cases"][:1])
    # one process asked which ops it provides, then one per provided op
    assert len(starts.read_text()) == 1 + len(SIX), f"{len(starts.read_text())} processes in {took:.1f} s"
    print(f"6-op --cmd run without --op: {took:.1f} s")


def test_a_program_serving_only_its_first_requests_op_still_works(tmp_path):
    """A program written for one process per op (it serves the op of its first request and
    answers not_provided otherwise) answers the probe "none": verify then asks each op in
    its own process, as before."""
    toy = tmp_path / "first.py"
    toy.write_text(
        "import json, sys\nreqs = [json.loads(ln) for ln in sys.stdin]\nop = reqs[0]['op']\n"
        "for r in reqs:\n    q = [float(t) for t in r['inputs']['q']] if op == 'conjugate' else None\n"
        "    print(json.dumps({'outputs': {'out': [q[0], -q[1], -q[2], -q[3]]}} if q else {'not_provided': True}))\n"
    )
    _, _, res = run_json(tmp_path, "--cmd", f"{PY} {toy}", "--op", "pure", "--op", "conjugate", "--op", "vec")
    assert res["conjugate"]["status"] == "pass" and res["pure"]["status"] == res["vec"]["status"] == "not provided"


# ---------------------------------------------------------------------------- the CLI
def test_help_says_quatspec_verify_and_lists_each_option_once():
    p = verify("--help")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("usage: quatspec-verify"), p.stdout[:80]
    usage_end = p.stdout.index("\n\n")
    body = p.stdout[usage_end:]
    options = sorted(set(re.findall(r"\[(--[a-z][a-z-]*)", p.stdout[:usage_end])))
    assert {"--cmd", "--op", "--junit", "--list-ops", "--timeout", "--json"} <= set(options), options
    for opt in options:
        listed = re.findall(rf"^\s+{re.escape(opt)}\b", body, re.M)
        assert len(listed) == 1, (opt, listed)
    assert "python -m conformance.verify" not in p.stdout


def test_unknown_op_suggests_the_close_name_without_listing_all():
    p = verify("--adapter", "rowan", "--op", "mulitply")
    assert p.returncode == 2, p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr, p.stderr
    assert "unknown operation 'mulitply' (did you mean 'multiply'?)" in lines[0], lines[0]
    assert f"--list-ops lists the {len(all_ops())} operations" in lines[0], lines[0]
    assert "slerp_shortest" not in lines[0] and len(lines[0]) < 200, lines[0]


def test_list_ops_prints_one_name_per_line():
    from conformance.vector_io import op_names

    p = verify("--list-ops")
    assert p.returncode == 0 and p.stderr == "", p.stderr
    names = p.stdout.splitlines()
    assert names == op_names(VECTORS) and len(names) > 100
    assert {"multiply", "log", "slerp_shortest", "to_rotvec_tangent"} <= set(names)
    p32 = verify("--list-ops", "--precision", "float32")
    assert p32.returncode == 0 and p32.stdout.splitlines() == op_names(VECTORS / "float32")


TOY_NORM_BUG = textwrap.dedent("""
    import json, math, sys
    for line in sys.stdin:
        req = json.loads(line)
        op = req["op"]
        x = {k: ([float(t) for t in v] if isinstance(v, list) else float(v)) for k, v in req["inputs"].items()}
        if op == "negate":
            out = {"outputs": {"out": [-c for c in x["q"]]}}
        elif op == "norm":
            out = {"outputs": {"out": [math.hypot(*x["q"][:3])]}}   # bug: forgets z
        else:
            out = {"not_provided": True}
        print(json.dumps(out), flush=True)
""")


def test_junit_is_well_formed_with_one_testcase_per_op(tmp_path):
    toy = tmp_path / "toy.py"
    toy.write_text(TOY_NORM_BUG)
    xml = tmp_path / "ci" / "verify.xml"
    ops = ["negate", "norm", "log", "conjugate"]
    p = verify("--cmd", f"{PY} {toy}", *[x for op in ops for x in ("--op", op)], "--junit", xml)
    assert p.returncode == 1, p.stderr
    root = ET.parse(xml).getroot()  # well-formed, or this raises
    suites = root.findall("testsuite") if root.tag == "testsuites" else [root]
    assert len(suites) == 1
    suite = suites[0]
    assert suite.get("name", "").startswith("quatspec-verify: ") and str(toy) in suite.get("name", "")
    tcs = {tc.get("name"): tc for tc in suite.findall("testcase")}
    assert sorted(tcs) == sorted(ops)
    assert all(tc.get("classname") == "quatspec.float64" for tc in tcs.values())
    assert suite.get("tests") == "4" and suite.get("failures") == "1" and suite.get("skipped") == "2"
    fail = tcs["norm"].find("failure")
    assert fail is not None and fail.get("message", "").startswith("norm: DEFECT"), fail
    assert "largest errors" in (fail.text or "") and "case '" in (fail.text or "")
    assert tcs["negate"].find("failure") is None and tcs["negate"].find("skipped") is None
    for op in ("log", "conjugate"):
        skipped = tcs[op].find("skipped")
        assert skipped is not None and skipped.get("message") == "not provided"
    assert table_rows(p.stdout)["norm"] == "DEFECT"  # the table is printed as well


def test_junit_names_a_crash_in_the_op_testcase(tmp_path):
    toy = tmp_path / "bad.py"
    toy.write_text(MISBEHAVING)
    target = cases("negate")[3]["id"]
    xml = tmp_path / "v.xml"
    p = verify("--cmd", f"{PY} {toy} segv {target}", "--op", "negate", "--op", "conjugate", "--junit", xml)
    assert p.returncode == 1, p.stderr
    suite = ET.parse(xml).getroot().find("testsuite")
    assert suite is not None
    tcs = {tc.get("name"): tc for tc in suite.findall("testcase")}
    err = tcs["negate"].find("system-err")
    assert tcs["negate"].find("failure") is not None and err is not None and repr(target) in (err.text or "")
    assert tcs["conjugate"].find("failure") is None
