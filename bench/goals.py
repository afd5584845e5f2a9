"""The speed, operation-count and weight goals (docs/benchmarks.md), computed from one run's results: each is a ratio of a
quatspec figure to an anchor figure measured in the same run, against a limit."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

C_EIGEN_OPS = ("multiply", "rotate", "to_matrix", "slerp_shortest")
C_SOPHUS_OPS = ("log", "exp", "to_rotvec", "from_rotvec")
JACOBIAN_LIMIT = 3.0
NUMPY_QUATERNION_LIMIT = 1.2  # log and exp within 1.2x numpy-quaternion
FASTEST_ANCHOR_LIMIT = 1.5  # within 1.5x the fastest anchor library


@dataclass(frozen=True)
class Goal:
    issue: int
    area: str
    goal: str
    measured: float | None  # quatspec's figure
    anchor: float | None  # the figure it is held against
    anchor_name: str
    unit: str
    limit: float = 1.0  # met when measured / anchor <= limit
    strict: bool = False  # met only when measured / anchor < limit

    @property
    def ratio(self) -> float | None:
        if self.measured is None or self.anchor is None or self.anchor <= 0:
            return None
        return self.measured / self.anchor

    @property
    def met(self) -> bool | None:
        """True / False, or None when a figure was not measured (never counted as met)."""
        r = self.ratio
        if r is None:
            return None
        return r < self.limit if self.strict else r <= self.limit


def c_goals(c: dict) -> list[Goal]:
    out: list[Goal] = []
    for cc, comp in c.get("compilers", {}).items():
        rows = {r["op"]: r for r in comp.get("rows", [])}
        for op in C_EIGEN_OPS + C_SOPHUS_OPS:
            r = rows.get(op, {})
            anchor = r.get("anchor", "Eigen 3.4" if op in C_EIGEN_OPS else "Sophus SO3")
            out.append(
                Goal(
                    9,
                    f"C {cc} -O2",
                    f"{op}: instructions/call <= {anchor}",
                    r.get("qs_ir"),
                    r.get("anchor_ir"),
                    anchor,
                    "Ir",
                )
            )
            if op in C_EIGEN_OPS:
                out.append(
                    Goal(
                        9,
                        f"C {cc} -O2",
                        f"{op}: time/call <= {anchor}",
                        r.get("qs_ns"),
                        r.get("anchor_ns"),
                        anchor,
                        "ns",
                    )
                )
        for op in C_EIGEN_OPS + C_SOPHUS_OPS:
            r = rows.get(op, {})
            out.append(
                Goal(
                    9,
                    f"C {cc} -O2",
                    f"{op}_with_jacobians: instructions <= {JACOBIAN_LIMIT:g}x {op}",
                    r.get("jac_ir"),
                    r.get("qs_ir"),
                    f"qs_{op}",
                    "Ir",
                    JACOBIAN_LIMIT,
                )
            )
    return out


def casadi_goals(cas: dict) -> list[Goal]:
    from .casadibench import GOAL_OPS

    qs, lie = cas.get("quatspec") or {}, cas.get("liecasadi") or {}

    def value(table, op):
        v = table.get(op)
        return v[0] if isinstance(v, (tuple, list)) else None

    return [
        Goal(
            9,
            "CasADi SX",
            f"{op}: SX instructions <= liecasadi",
            value(qs, op),
            value(lie, op),
            "liecasadi",
            "SX instr",
        )
        for op in GOAL_OPS
    ]


def ocp_goals(ocp: dict) -> list[Goal]:
    out: list[Goal] = []
    for cname, per in ocp.get("configs", {}).items():
        qs, lie = per.get("quatspec", {}), per.get("liecasadi", {})
        area = f"OCP {cname}"
        out += [
            Goal(9, area, "opti.solve() time <= liecasadi", qs.get("solve_s"), lie.get("solve_s"), "liecasadi", "s"),
            Goal(
                9, area, "IPOPT iterations <= liecasadi", qs.get("iterations"), lie.get("iterations"), "liecasadi", "it"
            ),
            Goal(
                9,
                area,
                "IPOPT function-evaluation time <= liecasadi",
                qs.get("eval_wall_s"),
                lie.get("eval_wall_s"),
                "liecasadi",
                "s",
            ),
        ]
    return out


def python_goals(p: dict) -> list[Goal]:
    out: list[Goal] = []
    rows = p.get("rows", {})
    for op in ("log", "exp"):
        r = rows.get(op, {})
        out.append(
            Goal(
                9,
                "NumPy 10^6",
                f"{op}: compiled path within {NUMPY_QUATERNION_LIMIT:g}x numpy-quaternion",
                r.get("quatspec"),
                r.get("numpy-quaternion"),
                "numpy-quaternion",
                "ns",
                NUMPY_QUATERNION_LIMIT,
            )
        )
    for op, r in rows.items():
        out.append(
            Goal(
                5,
                "NumPy 10^6",
                f"{op}: faster than rowan",
                r.get("quatspec"),
                r.get("rowan"),
                "rowan",
                "ns",
                strict=True,
            )
        )
        have = {a: r[a] for a in ("rowan", "scipy", "numpy-quaternion") if r.get(a) is not None}
        if have:
            name = min(have, key=lambda a: have[a])
            out.append(
                Goal(
                    5,
                    "NumPy 10^6",
                    f"{op}: within {FASTEST_ANCHOR_LIMIT:g}x of the fastest anchor",
                    r.get("quatspec"),
                    have[name],
                    name,
                    "ns",
                    FASTEST_ANCHOR_LIMIT,
                )
            )
    return out


def tangent_goals(t: dict) -> list[Goal]:
    """Every tangent-space Jacobian in fewer operations than SymForce's."""
    return [
        Goal(
            14,
            "tangent Jacobians",
            f"{r['op']}_with_tangent_jacobians: operations < SymForce",
            r.get("quatspec"),
            r.get("symforce"),
            "SymForce",
            "ops",
            strict=True,
        )
        for r in t.get("rows", [])
    ]


# the weight goals: limits in the figures' own units (bytes, seconds)
C_FILE_LIMIT = 1.0e6
VECTORS_LIMIT = 25.0e6
IMPORT_LIMIT_S = 0.15
COLD_MAKE_LIMIT_S = 120.0  # a fresh clone's first `make`: set-up, generation, build, check
WHEEL_LIMIT_S = 25.0


def build_goals(b: dict) -> list[Goal]:
    """Each weight goal against its limit (the anchor is the limit itself: met at ratio <= 1);
    a figure that could not be measured (a failed build) is listed unmeasured, never met."""
    imp = b.get("import", {})
    delta = imp["numpy_quatspec_s"] - imp["numpy_s"] if imp else None
    out = [
        Goal(28, "build", f"{Path(f).name} <= 1.0 MB", n, C_FILE_LIMIT, "1.0 MB", "bytes")
        for f, n in b.get("c_bytes", {}).items()
    ]
    out += [
        Goal(
            28,
            "build",
            "conformance vectors in git <= 25 MB",
            b.get("vectors_git_bytes"),
            VECTORS_LIMIT,
            "25 MB",
            "bytes",
        ),
        Goal(28, "build", "import quatspec <= import numpy + 0.15 s", delta, IMPORT_LIMIT_S, "0.15 s", "s"),
        Goal(
            28,
            "build",
            "pip wheel of a clean checkout < 25 s",
            b.get("wheel_s"),
            WHEEL_LIMIT_S,
            "25 s",
            "s",
            strict=True,
        ),
        Goal(
            28,
            "build",
            "cold make on a fresh clone < 2 min",
            b.get("cold_make_s"),
            COLD_MAKE_LIMIT_S,
            "2 min",
            "s",
            strict=True,
        ),
    ]
    return out


def all_goals(res: dict) -> list[Goal]:
    out: list[Goal] = []
    if isinstance(res.get("c"), dict):
        out += c_goals(res["c"])
    if isinstance(res.get("ocp"), dict):
        out += ocp_goals(res["ocp"])
    if isinstance(res.get("casadi"), dict):
        out += casadi_goals(res["casadi"])
    if isinstance(res.get("python"), dict):
        out += python_goals(res["python"])
    if isinstance(res.get("tangent"), dict):
        out += tangent_goals(res["tangent"])
    if isinstance(res.get("build"), dict):
        out += build_goals(res["build"])
    return out
