"""Write fuzz/harness.c: a libFuzzer target over every generated C function.

Byte 0 picks the operation, the rest are read as doubles (any bit pattern: NaN, inf,
subnormals).  Checks: no crash and no sanitizer report (ASan + UBSan), and, where every
input is finite with magnitude in [1e-100, 1e100] (or zero), the claims of each op's spec
field ``finite_domain``: its outputs ("values") and Jacobian entries ("jacobians") are
finite wherever the listed arguments are not all zero.
"""

import sys
from pathlib import Path

import spec


def condition(op, key, c_names):
    """The C condition (beyond "finite, moderate") under which op's results of kind
    ``key`` ("values" or "jacobians") must be finite, or None if the spec claims nothing.
    ``c_names``: each input's C expression (a pointer, or in[k] for a scalar)."""
    names = (op.finite_domain or {}).get(key)
    if names is None:
        return None
    a = {x.name: x for x in op.inputs}
    nonzero = [f"nz({c_names[n]}, {a[n].size})" if a[n].shape else f"({c_names[n]} != 0.0)" for n in names]
    return " && ".join(nonzero) or "1"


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
        c_names = {}
        for a in op.inputs:
            if a.shape == ():
                call.append(f"in[{off}]")
            else:
                lines.append(f"        const double *{a.name} = in + {off};")
                call.append(a.name)
            c_names[a.name] = call[-1]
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
        values, jacobians = condition(op, "values", c_names), condition(op, "jacobians", c_names)
        if values:
            lines.append(f"        if (ok && ({values})) finite_or_die(out, {out_n});")
        lines.append(f"        qs_{op.name}_with_jacobians({', '.join(call + outs + jacs)});")
        if values:  # the value part of the _with_jacobians call is the same program
            lines.append(f"        if (ok && ({values})) finite_or_die(out, {out_n});")
        if jacobians:
            lines.append(f"        if (ok && ({jacobians})) finite_or_die(jac, {out_n * n_in});")
        lines.append("        (void)ok; break; }")
    lines += ["    default: break;", "    }", "    return 0;", "}", ""]
    Path(out).write_text("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "build/fuzz/harness.c")
