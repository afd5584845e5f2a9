"""Orchestration: install the anchors, run every section, write results.md and results.png."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"


def install_requirements(log=print):
    log("bench: pip install -r bench/requirements.txt")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "-r", str(HERE / "requirements.txt")],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:  # offline: run with what is importable, report the rest missing
        log("bench: pip install failed; anchors that are not installed are reported as missing\n" + r.stderr[-500:])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    ap.add_argument("--no-install", action="store_true")
    ap.add_argument("--only", action="append", choices=["c", "python", "casadi", "generator"])
    args = ap.parse_args(argv)
    if not args.no_install:
        install_requirements()
    root = str(HERE.parent)
    for p in (root, os.path.join(root, "generated", "python")):  # this checkout's package first
        if p not in sys.path:
            sys.path.insert(0, p)
    from . import casadibench, cbench, genbench, machine, pybench, report, tangentbench

    cc, cxx = os.environ.get("CC", "cc"), os.environ.get("CXX", "c++")
    sections = args.only or ["c", "python", "casadi", "generator"]
    t0 = time.perf_counter()
    res: dict[str, object] = {"machine": machine.describe(cc, cxx)}
    if "c" in sections:
        res["c"] = cbench.run(cc=cc, cxx=cxx)
    if "python" in sections:
        res["python"] = pybench.run()
    if "casadi" in sections:
        res["casadi"] = casadibench.run()
    if "generator" in sections:
        res["generator"] = genbench.run()
        res["tangent"] = tangentbench.run()  # operation counts against SymForce: results/tangent.md
    res["wall_s"] = time.perf_counter() - t0
    RESULTS.mkdir(exist_ok=True)
    md = report.markdown(res)
    (RESULTS / "results.md").write_text(md)
    report.plot(res, RESULTS / "results.png")
    print(md)
    print(f"bench: wrote {RESULTS / 'results.md'} and {RESULTS / 'results.png'} in {res['wall_s']:.0f} s")
    return 0
