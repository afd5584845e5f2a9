"""`--junit FILE`: the result as JUnit XML, so that a library's own CI can run
`quatspec-verify` and show one test per op.

One ``<testsuite name="quatspec-verify: IMPL">``, one ``<testcase classname="quatspec.PRECISION"
name="OP">`` per op: a failing op (FAIL, DEFECT, or any status but pass, not provided and no
case) has a ``<failure>`` whose message is its summary line and whose text is its largest
errors; an op not provided (or with no case selected) is ``<skipped>``; a case that crashed
or hung is named in the op's ``<system-err>``.  Results are read through OpResult's public
API and render's, tolerant of statuses added later.  Standard library only.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

from . import render

SKIPPED = ("not provided", "no case")  # statuses that are neither a pass nor a failure
# characters XML 1.0 cannot hold (a program's stderr may carry escape sequences)
_NOT_XML = re.compile("[^\t\n\r\x20-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _clean(text) -> str:
    return _NOT_XML.sub("?", str(text))


def _summary(r) -> str:
    try:
        return render.summary(r)
    except Exception:  # a status render does not summarize (yet)
        return f"{r.op}: {r.status}"


def _largest(r, show) -> str:
    if show <= 0:
        return ""
    try:
        return render.largest(r, show)
    except Exception:
        return ""


def _kind(r) -> str:
    try:
        return "DEFECT" if r.defect() is not None else "FAIL"
    except Exception:
        return str(r.status).upper()


def junit_tree(name: str, precision, results, show: int = 5, seconds=None, incidents=()) -> ET.ElementTree:
    """The XML tree: ``name`` the implementation's, ``precision`` a judge.Precision (or its
    name), ``seconds`` {op: seconds its run took}, ``incidents`` [(op or None, line)]."""
    pname = getattr(precision, "name", precision)
    seconds = seconds or {}
    notes: dict = {}
    for op, line in incidents:
        notes.setdefault(op, []).append(line)
    suite = ET.Element("testsuite", name=_clean(f"quatspec-verify: {name}"))
    counts = {"tests": 0, "failures": 0, "skipped": 0}
    for r in results:
        counts["tests"] += 1
        case = ET.SubElement(
            suite, "testcase", classname=f"quatspec.{pname}", name=r.op, time=f"{seconds.get(r.op, 0.0):.3f}"
        )
        status = r.status
        if status in SKIPPED:
            counts["skipped"] += 1
            ET.SubElement(case, "skipped", message=status)
        elif status != "pass":
            counts["failures"] += 1
            failure = ET.SubElement(case, "failure", message=_clean(_summary(r)), type=_kind(r))
            failure.text = _clean(_largest(r, show))
        if r.op in notes:
            ET.SubElement(case, "system-err").text = _clean("\n".join(notes[r.op]))
    others = [line for op, lines in notes.items() if op not in {r.op for r in results} for line in lines]
    if others:  # not about one op (an implementation given up)
        ET.SubElement(suite, "system-err").text = _clean("\n".join(others))
    total = sum(seconds.values())
    attrs = {k: str(v) for k, v in counts.items()} | {"errors": "0", "time": f"{total:.3f}"}
    suite.attrib.update(attrs)
    root = ET.Element("testsuites", {"name": "quatspec-verify", **attrs})
    root.append(suite)
    ET.indent(root)
    return ET.ElementTree(root)


def write(path, name: str, precision, results, show: int = 5, seconds=None, incidents=()) -> None:
    junit_tree(name, precision, results, show, seconds, incidents).write(
        Path(path), encoding="utf-8", xml_declaration=True
    )
