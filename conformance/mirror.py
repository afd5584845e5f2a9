"""The line-oriented text mirror of a vector file (conformance/vectors/<op>.txt), read by
the standalone C runner (conformance/c_runner/runner.c).

It is derived from the JSON text alone, so both stay in step (``python -m
conformance.vectors --check`` checks both).  Every double is written in C99 hex (%a,
exact, read with strtod); nan, inf and -inf as such.
"""

from __future__ import annotations

import json
import math

from .shapes import size
from .vector_io import decode

MIRROR_FORMAT = "quatspec-vectors-txt/2"


def _hex(x) -> str:
    f = decode(x)
    return f.hex() if math.isfinite(f) else repr(f)  # nan, inf, -inf: strtod reads them too


def mirror_text(doc) -> str:
    """The mirror of one vector document.  Line by line, fields separated by single spaces:

    quatspec-vectors-txt/2
    op <name>
    precision <float64|float32>
    tolerance_eps <hex>
    inputs <n> <name> <size> ...        (size 0 marks a scalar argument)
    outputs <n> <name> <size> ...
    cases <count>
    case <id>                           (the id is the rest of the line, spaces included)
    tags <n> <tag> ...                  (tags have no spaces)
    in <all inputs, concatenated in header order>
    out <all expected outputs, concatenated>
    scale <value scale>
    jac <d_arg name> <scale> <values...>   (one line per input; absent if not checked)
    nojac                                  (instead of the jac lines when not checked)
    end
    """

    def ident(t):
        if "\n" in t or "\r" in t:
            raise ValueError(f"case id {t!r} has a line break")
        return t

    def row(vals):
        return " ".join(_hex(x) for x in vals)

    lines = [MIRROR_FORMAT, f"op {doc['op']}", f"precision {doc.get('precision', 'float64')}"]
    lines.append(f"tolerance_eps {_hex(doc['tolerance_eps'])}")
    for key in ("inputs", "outputs"):
        parts = [f"{a['name']} {size(a['shape']) if a['shape'] else 0}" for a in doc[key]]
        lines.append(f"{key} {len(doc[key])} " + " ".join(parts))
    lines.append(f"cases {len(doc['cases'])}")
    for c in doc["cases"]:
        lines.append(f"case {ident(c['id'])}")
        if any(not t or any(ch.isspace() for ch in t) for t in c["tags"]):
            raise ValueError(f"case {c['id']!r}: a tag is empty or has a space: {c['tags']}")
        lines.append(" ".join(["tags", str(len(c["tags"]))] + c["tags"]))
        ins = []
        for a in doc["inputs"]:
            v = c["inputs"][a["name"]]
            ins += v if isinstance(v, list) else [v]
        lines.append("in " + row(ins))
        lines.append("out " + row(x for o in doc["outputs"] for x in c["expected"][o["name"]]))
        lines.append("scale " + _hex(c["scales"]["value"]))
        if c["jacobians"] is None:
            lines.append("nojac")
        else:
            for a in doc["inputs"]:
                k = f"d_{a['name']}"
                lines.append(f"jac {k} {_hex(c['scales'][k])} " + row(c["jacobians"][k]))
        lines.append("end")
    return "\n".join(lines) + "\n"


def with_mirrors(files: dict) -> dict:
    """{path.json: text} -> the same plus {path.txt: mirror}."""
    out = dict(files)
    for n, text in files.items():
        out[n[:-5] + ".txt"] = mirror_text(json.loads(text))
    return out
