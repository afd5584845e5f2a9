"""results.md (the goals table, computed from the run, then one section per benchmark) and results.png."""

from __future__ import annotations

import datetime

from . import tangentbench
from .goals import Goal, all_goals


def _f(x, nd=1):
    return "n/a" if x is None else f"{x:.{nd}f}"


def _table(head, rows):
    out = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _ratio(a, b, nd=2):
    return _f(a / b, nd) if a is not None and b else "n/a"


def _value(x, unit):
    if x is None:
        return "n/a"
    if unit == "s":
        return f"{1e3 * x:.1f} ms"
    if unit in ("it", "SX instr"):
        return f"{x:.0f}"
    return f"{x:.{2 if unit == 'ns' else 1}f} {unit}"


def status(g: Goal) -> str:
    return {True: "**met**", False: "**not met**", None: "not measured"}[g.met]


def goals_section(goals: list[Goal]) -> str:
    met = sum(g.met is True for g in goals)
    missed = sum(g.met is False for g in goals)
    unknown = sum(g.met is None for g in goals)
    rows = [
        [
            g.issue,
            g.area,
            g.goal,
            _value(g.measured, g.unit),
            f"{_value(g.anchor, g.unit)} ({g.anchor_name})",
            _f(g.ratio, 2),
            ("< " if g.strict else "<= ") + f"{g.limit:g}",
            status(g),
        ]
        for g in goals
    ]
    return "\n".join(
        [
            "## Goals",
            "",
            f"{met} met, {missed} not met, {unknown} not measured (of {len(goals)}). Each row is computed from "
            "this run: ratio = quatspec / anchor, met when the ratio is within the limit. A figure that could not "
            "be measured (anchor not installed, no valgrind) is `not measured`, never met.",
            "",
            _table(["issue", "area", "goal", "quatspec", "anchor", "ratio", "limit", "status"], rows),
            "",
        ]
    )


def _breakdown(b: dict, top=4) -> str:
    items = sorted(b.items(), key=lambda kv: -kv[1])[:top]
    return ", ".join(f"{fn} {v:.0f}" for fn, v in items if v >= 0.5) or "n/a"


def c_section(c) -> str:
    if "error" in c:
        return f"## C\n\nskipped: {c['error']}\n"
    parts = [
        "## C: generated qs_* against Eigen 3.4 and Sophus SO3, float32 qsf_* (-O2, in-cache arrays of 4096)",
        "",
        "Per call: callgrind instructions (Ir, libm included) and best-of time, the empty-call baseline of the "
        "same signature subtracted from both sides. The C++ anchors are compiled with the C compiler's C++ "
        f"sibling. Sophus: {c.get('sophus', 'n/a')}.",
        "",
    ]
    for cc, comp in c["compilers"].items():
        if "error" in comp:
            parts += [f"### {cc}", "", f"skipped: {comp['error']}", ""]
            continue
        rows = []
        for r in comp["rows"]:
            rows.append(
                [
                    r["op"],
                    r["anchor"],
                    _f(r["qs_ir"]),
                    _f(r["anchor_ir"]),
                    _ratio(r["qs_ir"], r["anchor_ir"]),
                    _f(r["qs_ns"], 2),
                    _f(r["anchor_ns"], 2),
                    _ratio(r["qs_ns"], r["anchor_ns"]),
                    _f(r["jac_ir"]),
                    _ratio(r["jac_ir"], r["qs_ir"]),
                    _f(r["jac_ns"], 2),
                ]
            )
        base = ", ".join(f"{k} {v[1]:.0f} Ir / {v[0]:.2f} ns" for k, v in comp["baselines"].items() if v[1] is not None)
        b = comp.get("breakdown", {})
        where = []
        for r in comp["rows"]:
            k = "qs_" + r["op"]
            where.append(
                [
                    r["op"],
                    _breakdown(b.get(k, {})),
                    _breakdown(b.get(k + "_with_jacobians", {})),
                    _breakdown(b.get(r["anchor_kernel"], {})),
                ]
            )
        parts += [
            f"### {cc}",
            "",
            f"`{comp['cc']}`; `{comp['cxx']}`.",
            "",
            _table(
                [
                    "op",
                    "anchor",
                    "qs Ir",
                    "anchor Ir",
                    "qs/anchor Ir",
                    "qs ns",
                    "anchor ns",
                    "qs/anchor ns",
                    "_with_jacobians Ir",
                    "jac/plain Ir",
                    "jac ns",
                ],
                rows,
            ),
            "",
            f"Baselines subtracted: {base or 'n/a'}.",
            "",
            "Where the instructions go (callgrind self Ir per call of the largest functions; the op's own body is "
            "its name, the rest are libm):",
            "",
            _table(["op", "qs", "qs _with_jacobians", "anchor"], where),
            "",
        ]
        if comp.get("float_rows"):
            parts.append(float_subsection(cc, comp))
    return "\n".join(parts)


def float_subsection(cc: str, comp: dict) -> str:
    """qsf_* as measured in this run beside the quoted cmath3d figure (labelled as quoted in the
    column head, never entered as a goal) and this run's double qs_* and anchor."""
    double = {r["op"]: r for r in comp["rows"]}
    quoted = comp["float_rows"][0]["quoted"]
    rows = []
    for r in comp["float_rows"]:
        q, d = r["quoted"], double.get(r["op"], {})
        rows.append(
            [
                r["op"],
                _f(r["qsf_ir"]),
                _f(r["qsf_ns"], 2),
                _f(q["ir"]),
                _ratio(r["qsf_ir"], q["ir"]),
                _f(d.get("qs_ir")),
                f"{_f(d.get('anchor_ir'))} ({d.get('anchor', 'n/a')})",
                _ratio(r["qsf_ir"], d.get("qs_ir")),
                _breakdown(comp.get("breakdown", {}).get(r["kernel"], {})),
                q["note"],
            ]
        )
    name = quoted["name"]
    across = "" if cc == "gcc" else f" Under {cc} the qsf/{name} ratio compares across compilers."
    return "\n".join(
        [
            f"#### {cc}: float32 (qsf_*, generated/c_float) against {name}",
            "",
            f"qsf_* measured in this run as above (float inputs: the same quaternions rounded to float; float "
            f"empty-call baselines). **{name} is not measured here**: its column is quoted ({quoted['source']})."
            f"{across} Issue 11 sets no limit against it, so the goals table has no row for it.",
            "",
            _table(
                [
                    "op",
                    "qsf Ir (measured)",
                    "qsf ns (measured)",
                    f"{name} Ir (FIELD-NOTES figure, not measured here)",
                    f"qsf/{name} Ir (quoted anchor)",
                    "qs double Ir (this run)",
                    "anchor double Ir (this run)",
                    "qsf/qs double Ir",
                    "where qsf's instructions go",
                    "note",
                ],
                rows,
            ),
            "",
        ]
    )


def ocp_section(o) -> str:
    if "error" in o:
        return f"## Optimal control\n\nskipped: {o['error']}\n"
    parts = [
        f"## Optimal control: {o['n_steps']}-step attitude slew, casadi.Opti + IPOPT",
        "",
        "The same problem written with quatspec.casadi, liecasadi and a hand-written exp map (bench/ocpbench.py); "
        f"best of {o['repeats']} fresh problems each, the variants interleaved. `solve` is the wall time of "
        "`opti.solve()` (building the solver and its derivative functions, then IPOPT); `eval` is the time IPOPT "
        "spent in function evaluations (sum of the t_wall_nlp_* stats; t_proc_* beside it); `build` is writing "
        "the problem in Python.",
        "",
    ]
    if o.get("missing"):
        parts += ["Missing: " + "; ".join(f"{k}: {v}" for k, v in o["missing"].items()), ""]
    for cname, per in o["configs"].items():
        qs = per.get("quatspec", {})
        rows = []
        for v, r in per.items():
            rows.append(
                [
                    v,
                    r["iterations"],
                    r["status"],
                    f"{r['objective']:.10g}",
                    _value(r["solve_s"], "s"),
                    _value(r["eval_wall_s"], "s"),
                    _value(r["eval_proc_s"], "s"),
                    _value(r["build_s"], "s"),
                    _ratio(qs.get("solve_s"), r["solve_s"]),
                    _ratio(qs.get("eval_wall_s"), r["eval_wall_s"]),
                ]
            )
        parts += [
            f"### {cname}",
            "",
            _table(
                [
                    "variant",
                    "iterations",
                    "status",
                    "objective",
                    "solve",
                    "eval (wall)",
                    "eval (proc)",
                    "build",
                    "quatspec/this solve",
                    "quatspec/this eval",
                ],
                rows,
            ),
            "",
        ]
    ins = o.get("instructions", {})
    qs_ins = ins.get("quatspec", {})
    rows = [
        [
            v,
            r["step"],
            _ratio(qs_ins.get("step"), r["step"]),
            r["residual"],
            _ratio(qs_ins.get("residual"), r["residual"]),
        ]
        for v, r in ins.items()
    ]
    parts += [
        "SX instructions of one step (q, omega, dt symbols) and of the terminal residual (q, q_goal symbols):",
        "",
        _table(["variant", "step", "quatspec/this", "residual", "quatspec/this"], rows),
        "",
    ]
    return "\n".join(parts)


def casadi_section(c) -> str:
    if "error" in c:
        return f"## CasADi\n\nskipped: {c['error']}\n"
    from .casadibench import PAIRS

    lie, qs = c.get("liecasadi") or {}, c.get("quatspec")
    rows = []
    for p in PAIRS:
        q = qs.get(p.quatspec) if qs else None
        lv = lie.get(p.liecasadi) if p.liecasadi else None
        qv, qad, qspec = q if isinstance(q, (tuple, list)) else ((q or "n/a"),) * 3
        lval, lad = lv if isinstance(lv, (tuple, list)) else (("n/a" if lv is None else lv),) * 2
        ratio = _ratio(qv, lval) if isinstance(qv, int) and isinstance(lval, int) else "n/a"
        rows.append([p.label, qv, qad, qspec, lval, lad, ratio])
    note = (
        "**CasADi target not available** (`quatspec.casadi` not importable): only liecasadi is measured."
        if qs is None
        else "quatspec from `quatspec.casadi.function(op)` (SX); liecasadi's expressions in bench/casadibench.py."
    )
    return "\n".join(
        [
            "## CasADi: SX `n_instructions()`",
            "",
            note + " `AD Jacobian`: a Function of `jacobian(value, inputs)`, what IPOPT's derivatives are built from; "
            "`spec Jacobian`: `function(op + '_with_jacobians')` (value and the spec's Jacobians).",
            "",
            _table(
                [
                    "op",
                    "quatspec value",
                    "quatspec AD Jacobian",
                    "quatspec spec Jacobian",
                    "liecasadi value",
                    "liecasadi AD Jacobian",
                    "quatspec/liecasadi value",
                ],
                rows,
            ),
            "",
        ]
    )


def py_section(p) -> str:
    anchors = ["rowan", "scipy", "numpy-quaternion"]
    rows = []
    for op, r in p["rows"].items():
        qs = r["quatspec"]
        cells = [op, _f(qs), _f(r.get("quatspec_pure"))] + [_f(r.get(a)) for a in anchors]
        cells += [
            _ratio(qs, r.get("numpy-quaternion")),
            _ratio(r.get("quatspec_pure"), r.get("numpy-quaternion")),
            _ratio(qs, r.get("rowan")),
            f"{_f(r['quatspec_jac'])}" + ("" if r["jac_n"] == p["n"] else f" (N={r['jac_n']:.0e})"),
            _ratio(r["quatspec_jac"], qs),
        ]
        rows.append(cells)
    miss = "".join(f"\n- {k}: {v}" for k, v in p["missing"].items())
    return "\n".join(
        [
            f"## Python: batches of {p['n']:.0e}, ns per element (best of {p['repeats']})",
            "",
            "scipy includes `Rotation.from_quat`/`as_quat` from and to raw arrays; its log/exp go through the "
            "rotation vector. numpy-quaternion's array views are free. n/a: the anchor has no elementwise version.",
            "",
            f"quatspec ran through {p.get('path', 'pure NumPy')}; the goals are judged on that column. "
            "`quatspec pure` is the same package with its compiled path switched off (the pure-NumPy fallback).",
            "",
            _table(
                [
                    "op",
                    "quatspec",
                    "quatspec pure",
                    "rowan",
                    "scipy",
                    "numpy-quaternion",
                    "quatspec/npq",
                    "pure/npq",
                    "quatspec/rowan",
                    "quatspec _with_jacobians",
                    "jac/plain",
                ],
                rows,
            ),
            "",
            f"Memory floor (read two (N,4) arrays, write one): {p['floor_ns']:.1f} ns/element."
            + (f"\n\nMissing:{miss}" if miss else ""),
            "",
        ]
    )


def gen_section(g) -> str:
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
            f"Slowest lowerings: {top or 'n/a'}.",
            "",
        ]
    )


def build_section(b) -> str:
    imp = b["import"]
    wheel = "not built" if b["wheel_s"] is None else f"{b['wheel_s']:.1f} s"
    cold = "failed" if b.get("cold_make_s") is None else f"{b['cold_make_s']:.0f} s"
    rows = [[f"`{f}`", f"{n / 1e6:.2f} MB"] for f, n in b["c_bytes"].items()]
    rows += [
        ["conformance vectors as git holds them", f"{b['vectors_git_bytes'] / 1e6:.1f} MB"],
        [
            f"`import numpy` / `import numpy, quatspec` (fresh interpreters, best of {imp['runs']})",
            f"{imp['numpy_s'] * 1e3:.0f} ms / {imp['numpy_quatspec_s'] * 1e3:.0f} ms",
        ],
        ["`pip wheel .` of a clean checkout (no build isolation)", wheel],
        ["`make` in a fresh clone (set-up from pip's cache, build, check)", cold],
    ]
    return "\n".join(["## Build", "", _table(["what", "figure"], rows), ""])


SECTIONS = {
    "c": c_section,
    "ocp": ocp_section,
    "casadi": casadi_section,
    "python": py_section,
    "generator": gen_section,
    "tangent": tangentbench.markdown,
    "build": build_section,
}


def markdown(res, partial=False) -> str:
    m = res["machine"]
    when = res.get("date") or datetime.date.today().isoformat()
    what = (
        f"a partial run (`python -m bench --only {' --only '.join(res.get('sections', []))}`)"
        if partial
        else "`make bench` (`python -m bench`)"
    )
    parts = [
        "# quatspec benchmarks",
        "",
        f"Generated by {what} on {when} in {res['wall_s']:.0f} s. All figures are from this one run on this "
        "machine; every goal is a ratio against anchors measured in it. Timings are noisy on a shared machine; "
        "callgrind instruction counts and SX instruction counts are not (docs/benchmarks.md).",
        "",
        _table(["machine", ""], [[k, v] for k, v in m.items()]),
        "",
        goals_section(all_goals(res)),
    ]
    for key, render in SECTIONS.items():
        if isinstance(res.get(key), dict):
            parts.append(render(res[key]))
    return "\n".join(parts)


def plot(res, path):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    comps = [(cc, comp) for cc, comp in (res.get("c") or {}).get("compilers", {}).items() if "rows" in comp]
    panels = len(comps) + (1 if "python" in res else 0)
    if not panels:
        return
    fig, axes = plt.subplots(1, panels, figsize=(6.5 * panels, 4.8), squeeze=False)
    for ax, (cc, comp) in zip(axes[0], comps):
        rows = comp["rows"]
        x = range(len(rows))
        w = 0.27
        ax.bar([i - w for i in x], [r["qs_ir"] or 0 for r in rows], w, label="quatspec C")
        ax.bar(list(x), [r["anchor_ir"] or 0 for r in rows], w, label="anchor (Eigen 3.4 / Sophus SO3)")
        ax.bar([i + w for i in x], [r["jac_ir"] or 0 for r in rows], w, label="quatspec _with_jacobians")
        ax.set_xticks(list(x), [r["op"] for r in rows], rotation=25)
        ax.set_yscale("log")
        ax.set_ylabel("callgrind instructions / call")
        ax.set_title(f"C, {cc} -O2, arrays of 4096")
        ax.legend(fontsize=8)
    if "python" in res:
        ax = axes[0][-1]
        rows = res["python"]["rows"]
        ops = list(rows)
        libs = ["quatspec", "quatspec_pure", "rowan", "scipy", "numpy-quaternion"]
        w = 0.16
        for k, lib in enumerate(libs):
            ax.bar([i + (k - 2) * w for i in range(len(ops))], [rows[o].get(lib) or 0 for o in ops], w, label=lib)
        ax.set_xticks(range(len(ops)), ops, rotation=25)
        ax.set_yscale("log")
        ax.set_ylabel("ns / element")
        ax.set_title(f"Python, batches of {res['python']['n']:.0e}")
        ax.legend(fontsize=8)
    m = res["machine"]
    fig.suptitle(f"{m['CPU']}; Eigen {m['Eigen']}; numpy {m['numpy']}", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
