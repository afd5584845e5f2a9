"""Orchestration: install the anchors, run every section, write the report.

A full run (`make bench`) writes bench/results/results.md, results.json (the raw figures
the report was made from) and results.png.  `--only SECTION` runs some sections and writes
build/bench/partial/ instead, so a partial run never replaces the committed full report.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
RESULTS = HERE / "results"
PARTIAL = HERE.parent / "build" / "bench" / "partial"
SECTIONS = ("c", "ocp", "casadi", "python", "generator", "tangent", "build")


def install_requirements(log=print):
    log("bench: pip install -r bench/requirements.txt")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "-r", str(HERE / "requirements.txt")],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:  # offline: run with what is importable, report the rest missing
        log("bench: pip install failed; anchors that are not installed are reported as missing\n" + r.stderr[-500:])


def output_dir(only) -> Path:
    return PARTIAL if only else RESULTS


def write(res: dict, out: Path, partial: bool) -> Path:
    from . import report

    out.mkdir(parents=True, exist_ok=True)
    md = report.markdown(res, partial=partial)
    (out / "results.md").write_text(md)
    (out / "results.json").write_text(json.dumps(res, indent=1, sort_keys=True) + "\n")
    report.plot(res, out / "results.png")
    return out / "results.md"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench", description=__doc__)
    ap.add_argument("--no-install", action="store_true")
    ap.add_argument("--only", action="append", choices=SECTIONS, help="run only these sections (repeatable)")
    args = ap.parse_args(argv)
    if not args.no_install:
        install_requirements()
    root = str(HERE.parent)
    for p in (root, os.path.join(root, "generated", "python")):  # this checkout's package first
        if p not in sys.path:
            sys.path.insert(0, p)
    from . import buildbench, casadibench, cbench, genbench, machine, ocpbench, pybench, tangentbench

    runners = {
        "c": cbench.run,
        "ocp": ocpbench.run,
        "casadi": casadibench.run,
        "python": pybench.run,
        "generator": genbench.run,
        "tangent": tangentbench.run,  # operation counts against SymForce
        "build": buildbench.run,  # what a user pays before the first call
    }
    sections = [s for s in SECTIONS if s in (args.only or SECTIONS)]
    t0 = time.perf_counter()
    res: dict[str, object] = {
        "machine": machine.describe(cbench.COMPILERS),
        "date": datetime.date.today().isoformat(),
        "sections": sections,
    }
    for s in sections:
        res[s] = runners[s]()
    res["wall_s"] = time.perf_counter() - t0
    path = write(res, output_dir(args.only), partial=bool(args.only))
    print(path.read_text())
    print(f"bench: wrote {path} (and results.json, results.png beside it) in {res['wall_s']:.0f} s")
    return 0
