"""results.md (Markdown tables with met / not met per goal) and results.png."""

from __future__ import annotations

import datetime


def _f(x, nd=1):
    return "n/a" if x is None else f"{x:.{nd}f}"


def _table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _met(ok):
    return "**met**" if ok else "**not met**"


def c_section(c):
    if "error" in c:
        return f"## C\n\nskipped: {c['error']}\n"
    rows, goals = [], []
    for r in c["rows"]:
        shared = not r["proxy"]
        ratio = r["qs_ir"] / r["eigen_ir"] if r["qs_ir"] and r["eigen_ir"] else None
        jr = r["jac_ir"] / r["qs_ir"] if r["qs_ir"] else None
        rows.append(
            [
                r["op"] + ("" if shared else " (Eigen proxy)"),
                _f(r["qs_ir"]),
                _f(r["eigen_ir"]),
                _f(r["anchor_ir"]),
                _f(ratio, 2),
                _f(r["qs_ns"], 2),
                _f(r["eigen_ns"], 2),
                _f(r["jac_ir"]),
                _f(r["jac_ns"], 2),
                _f(jr, 2),
            ]
        )
        if shared and ratio is not None:
            goals.append([f"{r['op']}: Ir/op <= Eigen", f"{r['qs_ir']:.1f} vs {r['eigen_ir']:.1f}", _met(ratio <= 1.0)])
    for r in c["rows"]:
        if r["qs_ir"]:
            jr = r["jac_ir"] / r["qs_ir"]
            goals.append([f"{r['op']}_with_jacobians <= 3x plain", f"{jr:.2f}x", _met(jr <= 3.0)])
    base = ", ".join(f"{k} {v[1]:.1f} Ir / {v[0]:.2f} ns" for k, v in c["baselines"].items() if v[1] is not None)
    return "\n".join(
        [
            "## C: generated qs_* against Eigen 3.4 (both -O2, in-cache arrays of 4096)",
            "",
            "Instructions (callgrind Ir, libm included) and best-of time per element, empty-call baseline "
            "of the same signature subtracted from both sides. `FIELD-NOTES` is the Eigen figure measured earlier "
            "on this kind of machine; the goals are judged against Eigen measured in this run.",
            "",
            _table(
                [
                    "op",
                    "qs Ir/op",
                    "Eigen Ir/op",
                    "Eigen FIELD-NOTES",
                    "qs/Eigen Ir",
                    "qs ns/op",
                    "Eigen ns/op",
                    "qs _with_jacobians Ir/op",
                    "jac ns/op",
                    "jac/plain Ir",
                ],
                rows,
            ),
            "",
            f"Baselines subtracted: {base}.",
            "",
            _table(["goal", "figure", "status"], goals),
            "",
        ]
    )


def py_section(p):
    anchors = ["rowan", "scipy", "numpy-quaternion"]
    rows, goals = [], []
    for op, r in p["rows"].items():
        qs = r["quatspec"]
        have = {a: r[a] for a in anchors if a in r}
        fastest = min(have.values()) if have else None
        cells = [op, _f(qs), _f(r.get("quatspec_pure"))] + [_f(r.get(a)) for a in anchors]
        cells += [
            _f(qs / r["rowan"], 2) if "rowan" in r else "n/a",
            _f(qs / fastest, 2) if fastest else "n/a",
            f"{_f(r['quatspec_jac'])}" + ("" if r["jac_n"] == p["n"] else f" (N={r['jac_n']:.0e})"),
            _f(r["quatspec_jac"] / qs, 2),
        ]
        rows.append(cells)
        if "rowan" in r:
            goals.append([f"{op}: faster than rowan", f"{qs / r['rowan']:.2f}x rowan", _met(qs < r["rowan"])])
        if fastest:
            name = min(have, key=have.get)
            goals.append(
                [f"{op}: within 1.5x of the fastest anchor", f"{qs / fastest:.2f}x {name}", _met(qs <= 1.5 * fastest)]
            )
    miss = "".join(f"\n- {k}: {v}" for k, v in p["missing"].items())
    return "\n".join(
        [
            f"## Python: batches of {p['n']:.0e}, ns per element (best of 3)",
            "",
            "scipy includes `Rotation.from_quat`/`as_quat` from and to raw arrays; its log/exp go through the "
            "rotation vector. numpy-quaternion's array views are free. n/a: the anchor has no elementwise version.",
            "",
            f"quatspec ran through {p.get('path', 'pure NumPy')}; the goals are judged on that column. "
            "`quatspec pure` is the same package with QUATSPEC_PURE_NUMPY=1 (its fallback).",
            "",
            _table(
                [
                    "op",
                    "quatspec",
                    "quatspec pure",
                    "rowan",
                    "scipy",
                    "numpy-quaternion",
                    "quatspec/rowan",
                    "quatspec/fastest",
                    "quatspec _with_jacobians",
                    "jac/plain",
                ],
                rows,
            ),
            "",
            f"Memory floor (read two (N,4) arrays, write one): {p['floor_ns']:.1f} ns/element."
            + (f"\n\nMissing:{miss}" if miss else ""),
            "",
            _table(["goal", "figure", "status"], goals),
            "",
        ]
    )


def casadi_section(c):
    if "error" in c:
        return f"## CasADi\n\nskipped: {c['error']}\n"
    lie = c["liecasadi"]
    qs = c["quatspec"]
    from .casadibench import FIELD_NOTES, OPS

    rows = []
    for op in OPS:
        lie_op = lie.get(op) if isinstance(lie, dict) else None
        lv, lj = lie_op if isinstance(lie_op, tuple) else ("n/a", "n/a")
        fn = FIELD_NOTES.get(op, ("n/a", "n/a"))
        if qs is None:
            qv = qj = qa = "-"
        elif isinstance(qs.get(op), tuple):
            qv, qj, qa = (x if x is not None else "n/a" for x in qs[op])
        else:
            qv = qj = qa = str(qs.get(op, "n/a"))
        rows.append([op, qv, qj, qa, lv, lj, f"{fn[0]} / {fn[1]}"])
    note = (
        (
            "**CasADi target not available** (`quatspec.casadi` not importable on this branch): only the liecasadi "
            "anchors are measured; the quatspec columns fill in once the target is merged."
        )
        if qs is None
        else "quatspec columns from `quatspec.casadi.function(name)`."
    )
    return "\n".join(
        [
            "## CasADi: SX `n_instructions()`",
            "",
            note,
            "",
            _table(
                [
                    "op",
                    "quatspec value",
                    "quatspec spec Jacobian",
                    "quatspec CasADi AD Jacobian",
                    "liecasadi value",
                    "liecasadi AD Jacobian",
                    "liecasadi FIELD-NOTES value / Jacobian",
                ],
                rows,
            ),
            "",
        ]
    )


def gen_section(g):
    lower = sorted(g["lower_s"].items(), key=lambda kv: -kv[1])
    top = ", ".join(f"{k} {v:.2f} s" for k, v in lower[:5])
    return "\n".join(
        [
            "## Generator",
            "",
            _table(
                ["what", "wall time"],
                [
                    ["full regeneration (`python -m generator --out <tmp>`)", f"{g['full_s']:.1f} s"],
                    ["regeneration after changing one op (today: everything is redone)", f"{g['one_op_s']:.1f} s"],
                    ["lowering, sum over ops", f"{sum(g['lower_s'].values()):.1f} s"],
                    ["rendering " + ", ".join(g["render_s"]), f"{sum(g['render_s'].values()):.1f} s"],
                ],
            ),
            "",
            f"Slowest lowerings: {top}. An incremental generator (cache each op's `Lowered` keyed by a hash "
            "of its spec entry) would pay one op's lowering plus rendering.",
            "",
        ]
    )


def markdown(res) -> str:
    m = res["machine"]
    parts = [
        "# quatspec benchmarks",
        "",
        f"Generated by `make bench` (`python -m bench`) on {datetime.date.today().isoformat()} in {res['wall_s']:.0f} s. "
        "All figures are from this one run on this machine; goals are ratios against anchors measured in it.",
        "",
        _table(["machine", ""], [[k, v] for k, v in m.items()]),
        "",
    ]
    if "c" in res:
        parts.append(c_section(res["c"]))
    if "python" in res:
        parts.append(py_section(res["python"]))
    if "casadi" in res:
        parts.append(casadi_section(res["casadi"]))
    if "generator" in res:
        parts.append(gen_section(res["generator"]))
    return "\n".join(parts)


def plot(res, path):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
    if "c" in res and "rows" in res["c"]:
        rows = res["c"]["rows"]
        x = range(len(rows))
        w = 0.27
        ax = axes[0]
        ax.bar([i - w for i in x], [r["qs_ir"] or 0 for r in rows], w, label="quatspec C")
        ax.bar(list(x), [r["eigen_ir"] or 0 for r in rows], w, label="Eigen 3.4 (log/exp: proxy)")
        ax.bar([i + w for i in x], [r["jac_ir"] or 0 for r in rows], w, label="quatspec _with_jacobians")
        ax.set_xticks(list(x), [r["op"] for r in rows], rotation=20)
        ax.set_yscale("log")
        ax.set_ylabel("callgrind instructions / op")
        ax.set_title("C, -O2, arrays of 4096")
        ax.legend(fontsize=8)
    if "python" in res:
        rows = res["python"]["rows"]
        ops = list(rows)
        libs = ["quatspec", "rowan", "scipy", "numpy-quaternion"]
        w = 0.2
        ax = axes[1]
        for k, lib in enumerate(libs):
            ax.bar([i + (k - 1.5) * w for i in range(len(ops))], [rows[o].get(lib, 0) for o in ops], w, label=lib)
        ax.set_xticks(range(len(ops)), ops, rotation=20)
        ax.set_yscale("log")
        ax.set_ylabel("ns / element")
        ax.set_title(f"Python, batches of {res['python']['n']:.0e}")
        ax.legend(fontsize=8)
    m = res["machine"]
    fig.suptitle(f"{m['CPU']}; {m['C compiler'].split(': ')[-1]}; Eigen {m['Eigen']}; numpy {m['numpy']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
