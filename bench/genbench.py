"""Generator: wall time of a full regeneration and of regenerating after one op changed."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _regen(out):
    env = dict(os.environ, PYTHONHASHSEED="0")
    t0 = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-m", "generator", "--out", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return time.perf_counter() - t0, p.stdout


def run(log=print) -> dict:
    log("  generator: two full regenerations into a temporary directory")
    with tempfile.TemporaryDirectory() as tmp:
        full, text = _regen(tmp)
        again, _ = _regen(tmp)  # what an edit of one op costs today: everything is redone
    # the generator's log: "  [i/n] <op>  derived + CSE 0.12 s, ..." and "  target <name> 42 ops into 4 files, 1.86 s"
    lower = {
        m.group(1): float(m.group(2))
        for m in re.finditer(r"^\s+(?:\[\s*\d+/\d+\]\s+)?(\S+)\s+derived \+ CSE\s+([\d.]+) s", text, re.M)
    }
    render = {
        m.group(1): float(m.group(2)) for m in re.finditer(r"target (\S+)\s+\d+ ops into \d+ files,\s+([\d.]+) s", text)
    }
    return {"full_s": full, "one_op_s": again, "lower_s": lower, "render_s": render}
