"""docs/accuracy.{json,png} (`make accuracy-plot`) are current.

- the cases and their rotation angles are those the current vectors give;
- quatspec's errors are what the current code gives (within half an eps, or 10%, for an
  ulp of libm between machines);
- every library the plot promises (rowan, scipy, numpy-quaternion, Eigen) is in it, with
  its version, on the ops it provides;
- the PNG was drawn from exactly this JSON (the SHA-256 in its "Source" text chunk).
The other libraries' errors are data about the versions the file names; they are not
recomputed here (the installed versions may differ).
"""

import json
import struct
import zlib

from conformance.vector_io import load
from tools import accuracy


def png_text(path) -> dict:
    """The tEXt / iTXt / zTXt chunks of a PNG, keyword -> text."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    out, i = {}, 8
    while i < len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        kind, body = data[i + 4 : i + 8], data[i + 8 : i + 8 + n]
        if kind == b"tEXt":
            key, _, text = body.partition(b"\0")
            out[key.decode("latin-1")] = text.decode("latin-1")
        elif kind == b"zTXt":
            key, _, rest = body.partition(b"\0")
            out[key.decode("latin-1")] = zlib.decompress(rest[1:]).decode("latin-1")
        elif kind == b"iTXt":
            key, _, rest = body.partition(b"\0")
            compressed, rest = rest[0], rest[2:]
            _, _, rest = rest.partition(b"\0")  # language tag
            _, _, text = rest.partition(b"\0")  # translated keyword
            out[key.decode("utf-8")] = (zlib.decompress(text) if compressed else text).decode("utf-8")
        i += 12 + n
    return out


DATA = json.loads(accuracy.DATA.read_text())


def test_the_plot_is_drawn_from_this_data():
    text = png_text(accuracy.PLOT)
    assert text.get("Source") == f"docs/accuracy.json sha256={accuracy.digest(accuracy.DATA.read_text())}"


def test_cases_and_angles_are_those_of_the_current_vectors():
    assert list(DATA["ops"]) == list(accuracy.OPS)
    for op, entry in DATA["ops"].items():
        chosen = accuracy.selected_cases(load(op))
        assert entry["cases"] == [c["id"] for _, c in chosen], op
        assert entry["angle"] == [float(f"{float(a):.17g}") for a, _ in chosen], op
        assert entry["pi_minus_angle"] == accuracy._pi_minus([a for a, _ in chosen]), op
        assert min(entry["angle"]) <= 1e-8 and max(entry["angle"]) > 3.14, op
    assert min(min(e["angle"]) for e in DATA["ops"].values()) <= 1e-300  # the range the issue asks for


def test_quatspec_errors_are_those_of_the_current_code():
    for op, entry in DATA["ops"].items():
        doc = load(op)
        now = accuracy.errors(doc, accuracy.selected_cases(doc), accuracy.quatspec_results)
        for cid, old, new in zip(entry["cases"], entry["errors"]["quatspec"], now):
            if accuracy.FAIL in (old, new):
                assert old == new, (op, cid, old, new)
            else:
                assert abs(old - new) <= max(0.5, 0.1 * max(old, new)), (op, cid, old, new)
        assert accuracy.FAIL not in now and max(now) <= doc["tolerance_eps"], op


def test_every_promised_library_is_in_the_plot():
    for lib in accuracy.LIBRARIES:
        assert lib in DATA["libraries"] and any(ch.isdigit() for ch in DATA["libraries"][lib]), lib
        ops = [op for op, e in DATA["ops"].items() if lib in e["errors"]]
        assert ops, f"{lib} provides none of {accuracy.OPS}"
        for op in ops:
            assert len(DATA["ops"][op]["errors"][lib]) == len(DATA["ops"][op]["cases"])
