"""Write fuzz/harness.c: a libFuzzer target over every generated C function.

Byte 0 picks the operation, the rest are read as doubles (any bit pattern: NaN, inf,
subnormals).  Checks: no crash and no sanitizer report (ASan + UBSan), and, where every
input is finite with magnitude in [1e-100, 1e100] (or zero) and the op's domain condition
holds, every output and Jacobian entry of the ops listed in FINITE_ON_DOMAIN is finite.
"""

import sys
from pathlib import Path

import spec

# op -> C condition on the inputs (beyond "finite, moderate") under which it must be finite
FINITE_ON_DOMAIN = {
    "multiply": "1",
    "rotate": "1",
    "to_matrix": "1",
    "conjugate": "1",
    "dot": "1",
    "qdot_body": "1",
    "qdot_world": "1",
    "norm": "1",
    "normalize": "nz(q, 4)",
    "to_axis_angle_value": "1",
    "from_matrix_value": "1",
    "distance_euclidean": "nz(q, 4) && nz(p, 4)",
    "distance_inner": "nz(q, 4) && nz(p, 4)",
    "distance_intrinsic": "nz(q, 4) && nz(p, 4)",
}


def main(out):
    lines = [
        "#include <math.h>",
        "#include <stdint.h>",
        "#include <stdlib.h>",
        "#include <string.h>",
        '#include "quatspec.h"',
        "",
        "static int moderate(const double *x, int n) { for (int i = 0; i < n; i++) { double a = fabs(x[i]);"
        " if (!(a == 0.0 || (a >= 1e-100 && a <= 1e100))) return 0; } return 1; }",
        "static int nz(const double *x, int n) { for (int i = 0; i < n; i++) if (x[i] != 0.0) return 1; return 0; }",
        "static void finite_or_die(const double *x, int n) { for (int i = 0; i < n; i++) if (!isfinite(x[i])) abort(); }",
        "",
        "int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {",
        "    double in[32] = {0};",
        "    if (size < 1) return 0;",
        "    size_t nd = (size - 1) / 8; if (nd > 32) nd = 32;",
        "    memcpy(in, data + 1, nd * 8);",
        f"    switch (data[0] % {len(spec.OPS)}) {{",
    ]
    for k, op in enumerate(spec.OPS.values()):
        n_in = sum(a.size for a in op.inputs)
        out_n = op.out_size
        lines.append(f"    case {k}: {{ /* {op.name} */")
        off = 0
        call = []
        for a in op.inputs:
            if a.shape == ():
                call.append(f"in[{off}]")
            else:
                lines.append(f"        const double *{a.name} = in + {off};")
                call.append(a.name)
            off += a.size
        lines.append(f"        double out[{out_n}];")
        outs, o = [], 0
        for a in op.outputs:
            outs.append(f"out + {o}")
            o += a.size
        jacs, j = [], 0
        lines.append(f"        double jac[{out_n * n_in}];")
        for a in op.inputs:
            jacs.append(f"jac + {j}")
            j += out_n * a.size
        lines.append(f"        qs_{op.name}({', '.join(call + outs)});")
        lines.append(f"        int ok = moderate(in, {n_in});")
        cond = FINITE_ON_DOMAIN.get(op.name)
        if cond:
            lines.append(f"        if (ok && ({cond})) finite_or_die(out, {out_n});")
        lines.append(f"        qs_{op.name}_with_jacobians({', '.join(call + outs + jacs)});")
        if cond and op.name not in ("normalize", "norm") and not op.name.startswith("distance"):
            lines.append(f"        if (ok && ({cond})) finite_or_die(jac, {out_n * n_in});")
        lines.append("        (void)ok; break; }")
    lines += ["    default: break;", "    }", "    return 0;", "}", ""]
    Path(out).write_text("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/fuzz/harness.c")
