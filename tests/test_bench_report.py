"""The benchmark's parsing and report logic on synthetic inputs (no compiler, no valgrind,
no timing): callgrind output, baseline subtraction, goals and their status, where a
partial run writes."""

from __future__ import annotations

from bench import cbench, goals, ocpbench, report, run

CALLGRIND_FILE = """version: 1
creator: callgrind-3.19.0
events: Ir
summary: 811224
totals: 811224
"""

ANNOTATE = """--------------------------------------------------------------------------------
Ir                file:function
--------------------------------------------------------------------------------
446,137 (55.00%)  ???:qs_log [/x/harness]
197,295 (24.32%)  ./math/../sysdeps/ieee754/dbl-64/s_atan.c:__atan_fma [/usr/lib/libm.so.6]
 40,950 ( 5.05%)  ./math/../sysdeps/x86/fpu/fenv_private.h:__atan_fma
 28,718 ( 3.54%)  ???:bench_run [/x/harness]
329,701 (20.00%)  ???:Eigen::Quaternion<double, 0> Eigen::QuaternionBase<Eigen::Map<Eigen::Quaternion<double, 0> const, 0, Eigen::Stride<0, 0> > >::slerp<Eigen::Map<Eigen::Quaternion<double, 0> const, 0, Eigen::Stride<0, 0> > >(double, Eigen::QuaternionBase<Eigen::Map<Eigen::Quaternion<double, 0> const, 0, Eigen::Stride<0, 0> > > const&) const [/x/harness]
      .           ???:main [/x/harness]
"""


def test_callgrind_total_and_breakdown():
    assert cbench.parse_total(CALLGRIND_FILE) == 811224
    assert cbench.parse_total("events: Ir\ntotals: 12\n") == 12
    b = cbench.parse_breakdown(ANNOTATE)
    assert b["qs_log"] == 446137
    assert b["__atan_fma"] == 197295 + 40950  # one function, two source files
    assert b["Eigen::Quaternion Eigen::QuaternionBase::slerp"] == 329701
    assert "main" not in b  # no cost recorded


def test_callgrind_without_total_is_an_error():
    try:
        cbench.parse_total("events: Ir\n")
    except ValueError as exc:
        assert "summary" in str(exc)
    else:
        raise AssertionError("no total must raise")


def test_times_and_baseline_subtraction():
    ns = cbench.parse_times("empty_ab_o 1.5\nqs_multiply 3.0\n\neigen_multiply 2.0\nempty_ab_ojj 2.0\n")
    ir = {"empty_ab_o": 12.0, "qs_multiply": 50.0, "eigen_multiply": 40.0, "empty_ab_ojj": 20.0}
    rows = {r["op"]: r for r in cbench.rows_from(ns, ir)}
    m = rows["multiply"]
    assert (m["qs_ns"], m["anchor_ns"], m["qs_ir"], m["anchor_ir"]) == (1.5, 0.5, 38.0, 28.0)
    assert m["jac_ns"] is None and m["jac_ir"] is None  # not measured: None, not 0
    assert rows["log"]["anchor"].startswith("Sophus") and rows["log"]["anchor_ir"] is None


def test_float_rows_subtract_float_baselines_and_carry_the_quote():
    ns = {"emptyf_ab_o": 1.0, "qsf_multiply": 2.5, "empty_ab_o": 0.5, "qsf_to_matrix": 2.0}
    ir = {"emptyf_ab_o": 12.0, "qsf_multiply": 40.0, "emptyf_abt_o": 14.0, "qsf_slerp_shortest": 214.0}
    rows = {r["op"]: r for r in cbench.float_rows_from(ns, ir)}
    assert (rows["multiply"]["qsf_ir"], rows["multiply"]["qsf_ns"]) == (28.0, 1.5)
    assert rows["slerp_shortest"]["qsf_ir"] == 200.0 and rows["slerp_shortest"]["qsf_ns"] is None
    assert rows["to_matrix"]["qsf_ns"] is None  # no float baseline: the double one is never used instead
    for r in rows.values():
        assert r["quoted"]["name"] == "cmath3d" and "not measured here" in r["quoted"]["source"]
        assert r["quoted"]["ir"] > 0


def test_find_sophus(tmp_path):
    (tmp_path / "sophus").mkdir()
    assert cbench.find_sophus({"SOPHUS_DIR": str(tmp_path)}) != tmp_path  # no so3.hpp yet
    (tmp_path / "sophus" / "so3.hpp").write_text("")
    (tmp_path / "SOPHUS_VERSION").write_text("1.24.6\n")
    assert cbench.find_sophus({"SOPHUS_DIR": str(tmp_path)}) == tmp_path
    assert cbench.sophus_version(tmp_path) == "1.24.6"


def _c_row(op, qs, anchor, jac, qs_ns=1.0, anchor_ns=1.0, anchor_name="Eigen 3.4"):
    return {
        "op": op,
        "anchor": anchor_name,
        "anchor_kernel": "anchor_" + op,
        "qs_ir": qs,
        "anchor_ir": anchor,
        "jac_ir": jac,
        "qs_ns": qs_ns,
        "anchor_ns": anchor_ns,
        "jac_ns": 3.0,
    }


def _synthetic():
    c_rows = [
        _c_row("multiply", 30.0, 37.0, 60.0, qs_ns=2.0, anchor_ns=1.0),  # Ir met, time not met
        _c_row("rotate", 70.0, 67.0, 250.0),  # Ir not met, jac 3.57x not met
        _c_row("log", 200.0, None, 500.0, anchor_name="Sophus SO3::log"),  # no Sophus: not measured
    ]
    return {
        "machine": {"CPU": "test CPU", "Eigen": "3.4.0", "numpy": "2"},
        "date": "2000-01-01",
        "wall_s": 1.0,
        "c": {
            "sophus": "Sophus not available",
            "compilers": {
                "gcc": {"cc": "gcc: x", "cxx": "g++: x", "rows": c_rows, "baselines": {}, "breakdown": {}},
                "clang": {"error": "clang not found"},
            },
        },
        "ocp": {
            "n_steps": 40,
            "repeats": 2,
            "missing": {},
            "instructions": {"quatspec": {"step": 60, "residual": 30}, "liecasadi": {"step": 64, "residual": 32}},
            "configs": {
                "MX (default)": {
                    v: {
                        "iterations": 8,
                        "status": "Solve_Succeeded",
                        "objective": 0.5,
                        "solve_s": s,
                        "eval_wall_s": e,
                        "eval_proc_s": e,
                        "build_s": 0.01,
                    }
                    for v, s, e in (("quatspec", 0.05, 0.02), ("liecasadi", 0.1, 0.01))
                }
            },
        },
        "casadi": {
            "quatspec": {"multiply": [40, 52, 78], "log": [178, 496, 494]},
            "liecasadi": {"multiply": [40, 52], "log": [27, 100]},
        },
        "python": {
            "n": 10**6,
            "repeats": 7,
            "floor_ns": 5.0,
            "missing": {},
            "rows": {
                "log": {
                    "quatspec": 36.0,
                    "quatspec_pure": 100.0,
                    "numpy-quaternion": 31.0,
                    "rowan": 170.0,
                    "quatspec_jac": 80.0,
                    "jac_n": 10**6,
                },
                "exp": {
                    "quatspec": 40.0,
                    "quatspec_pure": 90.0,
                    "numpy-quaternion": 26.0,
                    "rowan": 140.0,
                    "quatspec_jac": 70.0,
                    "jac_n": 10**6,
                },
            },
        },
        "tangent": {
            "source": "synthetic",
            "rows": [
                {"op": "multiply", "quatspec": 60, "symforce": 224},
                {"op": "inverse", "quatspec": 34, "symforce": 34},  # a tie: the goal is strict
                {"op": "rotate", "quatspec": 50, "symforce": None},  # SymForce not installed
            ],
        },
    }


def _by_goal(gs):
    return {(g.area, g.goal): g for g in gs}


def test_goals_are_computed_from_the_figures():
    gs = _by_goal(goals.all_goals(_synthetic()))
    assert gs[("C gcc -O2", "multiply: instructions/call <= Eigen 3.4")].met is True
    assert gs[("C gcc -O2", "multiply: time/call <= Eigen 3.4")].met is False
    assert gs[("C gcc -O2", "rotate: instructions/call <= Eigen 3.4")].met is False
    rot_jac = gs[("C gcc -O2", "rotate_with_jacobians: instructions <= 3x rotate")]
    assert rot_jac.met is False and abs(rot_jac.ratio - 250 / 70) < 1e-12
    assert gs[("C gcc -O2", "multiply_with_jacobians: instructions <= 3x multiply")].met is True
    assert gs[("C gcc -O2", "log: instructions/call <= Sophus SO3::log")].met is None  # anchor missing
    assert gs[("C gcc -O2", "log_with_jacobians: instructions <= 3x log")].met is True  # 2.5x, no anchor needed
    assert gs[("C gcc -O2", "exp: instructions/call <= Sophus SO3")].met is None  # op not in the rows at all
    clang = [g for g in gs.values() if g.area == "C clang -O2"]  # compiler missing: its goals stay, unmeasured
    assert len(clang) == len([g for g in gs.values() if g.area == "C gcc -O2"]) and {g.met for g in clang} == {None}
    assert gs[("OCP MX (default)", "opti.solve() time <= liecasadi")].met is True
    assert gs[("OCP MX (default)", "IPOPT iterations <= liecasadi")].met is True
    assert gs[("OCP MX (default)", "IPOPT function-evaluation time <= liecasadi")].met is False
    assert gs[("CasADi SX", "multiply: SX instructions <= liecasadi")].met is True  # equal counts meet it
    assert gs[("CasADi SX", "log: SX instructions <= liecasadi")].met is False
    assert gs[("CasADi SX", "rotate: SX instructions <= liecasadi")].met is None
    assert gs[("NumPy 10^6", "log: compiled path within 1.2x numpy-quaternion")].met is True  # 36/31 = 1.16
    assert gs[("NumPy 10^6", "exp: compiled path within 1.2x numpy-quaternion")].met is False  # 40/26 = 1.54
    tangent = "tangent Jacobians"
    assert gs[(tangent, "multiply_with_tangent_jacobians: operations < SymForce")].met is True
    assert gs[(tangent, "inverse_with_tangent_jacobians: operations < SymForce")].met is False
    assert gs[(tangent, "rotate_with_tangent_jacobians: operations < SymForce")].met is None


def _with_float_rows(res):
    ns = {"emptyf_ab_o": 1.0, "qsf_multiply": 2.0, "emptyf_a_o": 1.0, "qsf_to_matrix": 3.0}
    ir = {"emptyf_ab_o": 10.0, "qsf_multiply": 45.6, "emptyf_a_o": 10.0}  # multiply: 35.6 Ir
    gcc = res["c"]["compilers"]["gcc"]
    gcc["float_rows"] = cbench.float_rows_from(ns, ir)
    gcc["breakdown"] = {"qsf_multiply": {"qsf_multiply": 33.0, "sqrtf": 2.6}}
    return res


def test_float_section_quotes_cmath3d_as_quoted_and_adds_no_goal():
    plain, res = _synthetic(), _with_float_rows(_synthetic())
    assert [g.goal for g in goals.all_goals(res)] == [g.goal for g in goals.all_goals(plain)]
    assert not any("cmath3d" in g.anchor_name or "cmath3d" in g.goal for g in goals.all_goals(res))
    md = report.markdown(res)
    assert "cmath3d is not measured here" in md and "(FIELD-NOTES figure, not measured here)" in md
    quoted = {r["op"]: r["quoted"]["ir"] for r in res["c"]["compilers"]["gcc"]["float_rows"]}
    line = next(x for x in md.splitlines() if x.startswith("| multiply | 35.6 |"))
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[3] == f"{quoted['multiply']:.1f}" and cells[4] == f"{35.6 / quoted['multiply']:.2f}"
    assert cells[5] == "30.0" and cells[6] == "37.0 (Eigen 3.4)"  # this run's double qs and its anchor
    assert cells[7] == f"{35.6 / 30.0:.2f}" and cells[8] == "qsf_multiply 33, sqrtf 3"
    rot = next(x for x in md.splitlines() if x.startswith("| rotate | n/a |"))
    assert "| n/a |" in rot  # qsf_rotate not measured: no ratio against the quote either
    assert "#### gcc: float32" not in report.markdown(plain)  # results without float rows render as before


def test_strict_goal_is_not_met_on_a_tie():
    g = goals.Goal(5, "x", "faster", 2.0, 2.0, "a", "ns", strict=True)
    assert g.met is False and goals.Goal(5, "x", "no slower", 2.0, 2.0, "a", "ns").met is True


def test_markdown_lists_every_goal_with_its_status():
    res = _synthetic()
    md = report.markdown(res)
    gs = goals.all_goals(res)
    lines = [line for line in md.splitlines() if line.startswith(("| 9 |", "| 5 |", "| 14 |"))]
    assert len(lines) == len(gs)
    for g, line in zip(gs, lines):
        assert g.goal in line and report.status(g) in line
    met = sum(g.met is True for g in gs)
    assert f"{met} met, {sum(g.met is False for g in gs)} not met" in md
    assert "clang not found" in md and "Sophus not available" in md
    assert "| multiply | 60 | 224 | 0.27 |" in md  # the tangent section's own table
    assert "partial run" in report.markdown(dict(res, sections=["c"]), partial=True)


def test_partial_run_writes_elsewhere(tmp_path):
    assert run.output_dir(["c"]) == run.PARTIAL and run.output_dir(None) == run.RESULTS
    assert run.PARTIAL != run.RESULTS
    path = run.write(_synthetic(), tmp_path, partial=True)
    assert path.read_text().startswith("# quatspec benchmarks") and (tmp_path / "results.json").exists()


def test_ocp_stats_helpers():
    st = {"t_wall_nlp_f": 0.1, "t_wall_nlp_jac_g": 0.2, "t_proc_nlp_f": 1.0, "t_wall_callback_fun": 9.0}
    assert abs(ocpbench.eval_seconds(st) - 0.3) < 1e-15 and ocpbench.eval_seconds(st, "proc") == 1.0
    runs = [
        {"build_s": 2, "solve_s": 1, "eval_wall_s": 3, "eval_proc_s": 3, "iterations": 8},
        {"build_s": 1, "solve_s": 2, "eval_wall_s": 1, "eval_proc_s": 4, "iterations": 8},
    ]
    b = ocpbench.best_of(runs)
    assert (b["build_s"], b["solve_s"], b["eval_wall_s"], b["eval_proc_s"], b["runs"]) == (1, 1, 1, 3, 2)


def test_build_goals_hold_each_weight_against_its_limit():
    from bench.goals import build_goals
    from bench.report import build_section

    b = {
        "c_bytes": {"generated/c/quatspec.c": 2_900_000, "generated/c_float/quatspecf.c": 900_000},
        "vectors_git_bytes": 24_000_000,
        "import": {"numpy_s": 0.150, "numpy_quatspec_s": 0.200, "runs": 9},
        "wheel_s": 25.0,
        "cold_make_s": None,
    }
    met = {g.goal: g.met for g in build_goals(b)}
    assert met["quatspec.c <= 1.0 MB"] is False and met["quatspecf.c <= 1.0 MB"] is True
    assert met["conformance vectors in git <= 25 MB"] is True
    assert met["import quatspec <= import numpy + 0.15 s"] is True  # 0.05 s more
    assert met["pip wheel of a clean checkout < 25 s"] is False  # strict: 25 s is not under 25 s
    assert met["cold make on a fresh clone < 2 min"] is None  # unmeasured (it failed): never met
    assert {g.goal: g.met for g in build_goals({**b, "cold_make_s": 119.0})}["cold make on a fresh clone < 2 min"]
    text = build_section(b)
    assert "2.90 MB" in text and "150 ms / 200 ms" in text and "25.0 s" in text


def test_vectors_size_is_what_git_holds_at_head(tmp_path):
    """The vectors goal counts the committed bytes: not a file made beside them at build
    time (untracked), nor an uncommitted edit."""
    import subprocess

    from bench.buildbench import git_bytes

    def git(*args):
        subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=tmp_path, check=True)

    git("init", "-q")
    (tmp_path / "v").mkdir()
    (tmp_path / "v" / "a.json").write_text("x" * 100)
    (tmp_path / "v" / "b.json").write_text("y" * 20)
    (tmp_path / "other.json").write_text("z" * 7)
    git("add", ".")
    git("commit", "-q", "-m", "vectors")
    (tmp_path / "v" / "a.txt").write_text("m" * 1000)  # a mirror made at build time
    (tmp_path / "v" / "b.json").write_text("y" * 5000)  # edited, not committed
    assert git_bytes("v", tmp_path) == 120
    assert git_bytes("v/a.json", tmp_path) == 100
