"""The line-oriented text mirror of a vector file (<op>.txt), read by the standalone C
runner (conformance/c_runner/runner.c) and by anyone who would rather parse hex floats
than JSON.

The JSON is the one checked-in form; a mirror is derived from it alone, at build time
(:func:`write_mirrors`: ``make vectors-text``, and on demand wherever the C runner is run),
into build/vectors-text/ for quatspec's own set (float32/ under it) and beside the JSON
for any other set.  Every double is written in C99 hex (%a, exact, read with strtod); nan,
inf and -inf as such.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

from .errors import VectorFileError
from .shapes import size
from .vector_io import VECTOR_DIR, decode, op_names

MIRROR_FORMAT = "quatspec-vectors-txt/2"
ROOT = Path(__file__).resolve().parent.parent
TEXT_DIR = ROOT / "build" / "vectors-text"
# the modules a mirror's text comes from: a mirror older than one of them is remade
MIRROR_SOURCES = tuple(Path(__file__).resolve().parent / f for f in ("mirror.py", "shapes.py", "vector_io.py"))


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


def text_dir(directory: Path = VECTOR_DIR) -> Path:
    """Where the mirrors of the vector files in ``directory`` go: for quatspec's own set
    (conformance/vectors/ and its float32/) the same place under build/vectors-text/, which
    is not checked in; for any other set (a user's, a test's) ``directory`` itself."""
    directory = Path(directory).resolve()
    if directory.is_relative_to(VECTOR_DIR):
        return TEXT_DIR / directory.relative_to(VECTOR_DIR)
    return directory


def _stale(mirror: Path, made_from: list) -> bool:
    try:
        made = mirror.stat().st_mtime_ns
    except FileNotFoundError:
        return True
    return any(made < p.stat().st_mtime_ns for p in made_from)


def write_mirrors(directory: Path = VECTOR_DIR, names=None, force: bool = False) -> Path:
    """Make the mirror of every <op>.json in ``directory`` (one vector set, a precision's:
    every op of its index, or those in ``names``) that is missing or older than its JSON
    or than the code that writes it (MIRROR_SOURCES), or every one with ``force``; return the directory they are in
    (:func:`text_dir`).  Each is written to a temporary file and renamed into place, so a
    reader running beside (another test process) never sees half a file."""
    directory = Path(directory)
    out = text_dir(directory)
    for name in names or op_names(directory):
        source, mirror = directory / f"{name}.json", out / f"{name}.txt"
        try:
            if not force and not _stale(mirror, [source, *MIRROR_SOURCES]):
                continue
            text = mirror_text(json.loads(source.read_text()))
        except (OSError, ValueError) as exc:
            raise VectorFileError(f"{source}: no text mirror made ({exc})") from None
        out.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=out, prefix=f".{name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w") as f:
                f.write(text)
            os.chmod(tmp, 0o644)  # mkstemp makes it private; a mirror is as readable as its JSON
            os.replace(tmp, mirror)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    return out
