"""C99 float32 target: qsf_<op> over float, for embedded flight controllers.

The C renderer of generator/targets/c with the float flavour: every function is the spec
entry lowered for float32 (spec.vocabulary.FLOAT32: series lengths, rescaling thresholds and the
ordinary range derived from float's eps and exponent range), printed with float literals
and libm's float functions (sinf, sqrtf, ...), no double arithmetic anywhere.
"""

from __future__ import annotations

from ...target import CBuild, Check, Target
from ..c import FLOAT, declarations, render_flavour

NAME = "c_float"
OUT_DIR = "c_float"


def render(catalog, conventions):
    return render_flavour(catalog, conventions, FLOAT, OUT_DIR)


TARGET = Target(
    name=NAME,
    title="C99, float",
    language="c",
    out_dir=OUT_DIR,
    scalar="float32",
    covers="full",
    header_suffixes=(".c", ".h"),
    checks=(
        Check("c_float-runner", "c-runner", {"exe": f"build/{OUT_DIR}/qs_conformance"}),
        Check(
            "c_float",
            "c-abi",
            {"library": f"build/{OUT_DIR}/libquatspecf.so", "prefix": FLOAT.prefix, "scalar": "float"},
        ),
    ),
    render=render,
    signature=lambda op, jac: declarations(op, jac, FLOAT),
    c_build=CBuild(
        sources=(f"generated/{OUT_DIR}/quatspecf.c", f"generated/{OUT_DIR}/quatspecf_batch.c"),
        headers=(f"generated/{OUT_DIR}/quatspecf.h", f"generated/{OUT_DIR}/quatspecf_batch.h"),
        library="quatspecf",
        runner_sources=(f"generated/{OUT_DIR}/quatspec_dispatch.c",),
    ),
    requires=("cc",),
)
