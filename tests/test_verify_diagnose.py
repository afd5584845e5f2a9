"""verify's one-line hint (conformance.diagnose): an op whose failures match a convention
difference (component order, reversed product, passive rotation, degrees, the other frame)
says so, on that op only; a correct op gets no hint."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PROGRAM = ROOT / "tests" / "verify_programs" / "conventions.py"
OPS = ["multiply", "rotate", "from_axis_angle", "qdot_body"]

CASES = [  # variant, the op it breaks, what the hint must say
    ("xyzw", "multiply", "component order looks permuted"),
    ("reversed", "multiply", "product looks reversed"),
    ("passive", "rotate", "rotation looks passive"),
    ("degrees", "from_axis_angle", "taken in degrees"),
    ("world", "qdot_body", "taken in the world frame"),
]


def run(tmp_path, variant):
    out = tmp_path / f"{variant}.json"
    cmd = f"{sys.executable} {PROGRAM} --variant {variant}"
    args = [sys.executable, "-m", "conformance.verify", "--cmd", cmd, "--json", str(out), "--show", "0"]
    for op in OPS:
        args += ["--op", op]
    p = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode in (0, 1) and "Traceback" not in p.stderr, p.stderr
    return p, {o["op"]: o for o in json.loads(out.read_text())["ops"]}


@pytest.mark.parametrize("variant, op, says", CASES, ids=[c[0] for c in CASES])
def test_a_convention_mistake_gets_its_hint_on_its_op_only(tmp_path, variant, op, says):
    p, ops = run(tmp_path, variant)
    assert ops[op]["defect"] and says in (ops[op]["diagnosis"] or ""), ops[op]["diagnosis"]
    assert f"hint: {ops[op]['diagnosis'].split(': ', 1)[1]}" in p.stdout
    for other in OPS:
        if other != op:
            assert ops[other]["status"] == "pass" and ops[other]["diagnosis"] is None, (other, ops[other]["status"])
