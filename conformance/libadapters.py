"""Shipped verify adapters for other quaternion libraries, with their convention mappings.

Each adapter maps quatspec's conventions (scalar-first wxyz, Hamilton product, active
rotation, body/world angular velocity, half-angle distances, literal vs shortest slerp) onto
the library's and calls the library's own public function for the op; ops the library has no
function for are "not provided".  The mapping changes only conventions (component order,
frame, full vs half angle, the sign of from_matrix's result), never numerics: whatever the
library computes is what is compared with the vectors.

  rowan            wxyz arrays, module functions
  scipy            scipy.spatial.transform.Rotation (scalar_first=True); always normalizes
  numpy-quaternion quaternion.quaternion (wxyz), numpy ufuncs
  eigen            Eigen 3.4 Quaterniond through the C++ program conformance/eigen_adapter
"""

from __future__ import annotations

import math
import subprocess
import warnings
from pathlib import Path

import numpy as np

from .verify import Implementation, ProcessImplementation, VerifyError, table, verify

ROOT = Path(__file__).resolve().parent.parent
EIGEN_SOURCE = ROOT / "conformance" / "eigen_adapter" / "eigen_adapter.cpp"
EIGEN_BINARY = ROOT / "build" / "eigen_adapter"
EIGEN_INCLUDE = Path("/usr/include/eigen3")


def _finite_matrix(R):
    """scipy's from_matrix does not return on a matrix with inf/NaN entries (its
    orthogonalization never converges): such a case is refused, i.e. counted as failed."""
    R = np.reshape(R, (3, 3))
    if not np.all(np.isfinite(R)):
        raise ValueError("scipy adapter: not called with a non-finite matrix (scipy does not return)")
    return R


def _canonical(q):
    """The sign of q with w >= 0, quatspec's choice for from_matrix."""
    q = [float(x) for x in q]
    return [-x for x in q] if q[0] < 0 else q


class PythonLibrary(Implementation):
    """ops: {op: function(inputs) -> {output name: flat values}}; exceptions become a
    per-case "error" (the library refused the case), counted as a failure."""

    ops: dict = {}

    def run(self, doc, cases):
        fn = self.ops.get(doc["op"])
        if fn is None:
            return None
        results = []
        for c in cases:
            try:
                with warnings.catch_warnings(), np.errstate(all="ignore"):
                    warnings.simplefilter("ignore")
                    out = fn(c)
                results.append(("ok", {k: np.asarray(v, dtype=float).reshape(-1).tolist() for k, v in out.items()}, {}))
            except Exception as exc:  # the library rejects this input
                results.append(("error", f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"))
        return results


# ------------------------------------------------------------------------------ rowan
class Rowan(PythonLibrary):
    name = "rowan"

    def __init__(self, with_jacobians=True):
        try:
            import rowan
        except ImportError:
            raise VerifyError("rowan is not installed: pip install rowan (or `make setup`)") from None
        r = rowan
        self.name = f"rowan {r.__version__}"
        self.conventions = {"order": "wxyz (same)", "product": "Hamilton (same)", "jacobians": "none"}
        self.notes = {
            "qdot_body": "rowan.calculus.derivative(q, omega) = 1/2 q omega: body frame",
            "integrate_world": "rowan.calculus.integrate(q, omega, dt) = exp(omega dt/2) q: world frame",
            "slerp": "rowan.interpolate.slerp(q0, q1, t, ensure_shortest=False)",
            "slerp_shortest": "rowan.interpolate.slerp(q0, q1, t, ensure_shortest=True)",
            "distance_euclidean": "rowan.geometry.sym_distance (no normalization)",
            "distance_intrinsic": "rowan.geometry.sym_intrinsic_distance (half angle, as quatspec)",
            "from_matrix": "rowan.from_matrix, then the sign with w >= 0",
            "to_matrix": "rowan.to_matrix(q) (require_unit=True: refuses non-unit q)",
        }
        self.ops = {
            "conjugate": lambda c: {"out": r.conjugate(c["q"])},
            "inverse": lambda c: {"out": r.inverse(c["q"])},
            "norm": lambda c: {"out": r.norm(c["q"])},
            "normalize": lambda c: {"out": r.normalize(c["q"])},
            "multiply": lambda c: {"out": r.multiply(c["q"], c["p"])},
            "exp": lambda c: {"out": r.exp(c["q"])},
            "log": lambda c: {"out": r.log(c["q"])},
            "power": lambda c: {"out": r.power(c["q"], c["t"])},
            "rotate": lambda c: {"out": r.rotate(c["q"], c["v"])},
            "to_matrix": lambda c: {"out": r.to_matrix(c["q"])},
            "from_matrix": lambda c: {"out": _canonical(r.from_matrix(np.reshape(c["R"], (3, 3))))},
            "from_axis_angle": lambda c: {"out": r.from_axis_angle(c["axis"], c["angle"])},
            "to_axis_angle": self._to_axis_angle,
            "qdot_body": lambda c: {"out": r.calculus.derivative(c["q"], c["omega"])},
            "integrate_world": lambda c: {"out": r.calculus.integrate(c["q"], c["omega"], c["dt"])},
            "slerp": lambda c: {"out": r.interpolate.slerp(c["q0"], c["q1"], c["t"], ensure_shortest=False)},
            "slerp_shortest": lambda c: {"out": r.interpolate.slerp(c["q0"], c["q1"], c["t"], ensure_shortest=True)},
            "distance_euclidean": lambda c: {"out": r.geometry.sym_distance(c["q"], c["p"])},
            "distance_intrinsic": lambda c: {"out": r.geometry.sym_intrinsic_distance(c["q"], c["p"])},
        }
        self._r = r

    def _to_axis_angle(self, c):
        axis, angle = self._r.to_axis_angle(c["q"])
        return {"axis": axis, "angle": angle}


# ------------------------------------------------------------------------------ scipy
class Scipy(PythonLibrary):
    def __init__(self, with_jacobians=True):
        try:
            import scipy
            from scipy.spatial.transform import Rotation, Slerp
        except ImportError:
            raise VerifyError("scipy is not installed: pip install scipy (or `make setup`)") from None
        self.name = f"scipy {scipy.__version__} (spatial.transform.Rotation)"
        R = Rotation

        def rq(q):
            return R.from_quat(q, scalar_first=True)

        def quat(rot):
            return rot.as_quat(scalar_first=True)

        def slerp(c):
            s = Slerp([0.0, 1.0], R.from_quat([c["q0"], c["q1"]], scalar_first=True))
            return {"out": quat(s([c["t"]]))}

        def to_axis_angle(c):
            rv = rq(c["q"]).as_rotvec()
            a = float(np.linalg.norm(rv))
            return {"axis": rv / a if a > 0 else [1.0, 0.0, 0.0], "angle": a}

        self.conventions = {
            "order": "xyzw in scipy; mapped with scalar_first=True",
            "product": "Hamilton (same)",
            "inputs": "Rotation.from_quat normalizes every quaternion",
            "jacobians": "none",
        }
        self.notes = {
            "multiply": "(R(q) * R(p)).as_quat(): composition applies p first, as quatspec",
            "inverse": "R(q).inv()",
            "normalize": "R.from_quat(q).as_quat() (normalizes)",
            "from_matrix": "Rotation.from_matrix, then the sign with w >= 0",
            "from_axis_angle": "Rotation.from_rotvec(angle * axis)",
            "to_axis_angle": "as_rotvec(): angle = |r|, axis = r/|r| ((1,0,0) at 0)",
            "slerp_shortest": "scipy.spatial.transform.Slerp over times [0, 1] (shortest path; refuses t outside [0, 1])",
            "distance_intrinsic": "(R(q).inv() * R(p)).magnitude() / 2 (scipy gives the full angle)",
            "integrate_body": "R(q) * Rotation.from_rotvec(omega dt): body frame",
            "integrate_world": "Rotation.from_rotvec(omega dt) * R(q): world frame",
        }
        self.ops = {
            "multiply": lambda c: {"out": quat(rq(c["q"]) * rq(c["p"]))},
            "inverse": lambda c: {"out": quat(rq(c["q"]).inv())},
            "normalize": lambda c: {"out": quat(rq(c["q"]))},
            "rotate": lambda c: {"out": rq(c["q"]).apply(c["v"])},
            "to_matrix": lambda c: {"out": rq(c["q"]).as_matrix()},
            "from_matrix": lambda c: {"out": _canonical(quat(R.from_matrix(_finite_matrix(c["R"]))))},
            "from_rotvec": lambda c: {"out": quat(R.from_rotvec(c["r"]))},
            "to_rotvec": lambda c: {"out": rq(c["q"]).as_rotvec()},
            "from_axis_angle": lambda c: {"out": quat(R.from_rotvec(np.asarray(c["axis"]) * c["angle"]))},
            "to_axis_angle": to_axis_angle,
            "slerp_shortest": slerp,
            "distance_intrinsic": lambda c: {"out": (rq(c["q"]).inv() * rq(c["p"])).magnitude() / 2},
            "integrate_body": lambda c: {"out": quat(rq(c["q"]) * R.from_rotvec(np.asarray(c["omega"]) * c["dt"]))},
            "integrate_world": lambda c: {"out": quat(R.from_rotvec(np.asarray(c["omega"]) * c["dt"]) * rq(c["q"]))},
        }


# --------------------------------------------------------------------- numpy-quaternion
class NumpyQuaternion(PythonLibrary):
    def __init__(self, with_jacobians=True):
        try:
            import quaternion as nq
        except ImportError:
            raise VerifyError(
                "numpy-quaternion is not installed: pip install numpy-quaternion (or `make setup`)"
            ) from None
        self.name = f"numpy-quaternion {getattr(nq, '__version__', '?')}"

        def Q(v):
            return nq.quaternion(*v)

        def arr(q):
            return nq.as_float_array(q)

        self.conventions = {"order": "wxyz (same)", "product": "Hamilton (same)", "jacobians": "none"}
        self.notes = {
            "norm": "abs(q) (numpy-quaternion's q.norm() is the squared norm)",
            "power": "q ** t",
            "power_quat": "q ** p",
            "slerp": "quaternion.slerp_evaluate(q0, q1, t)",
            "slerp_shortest": "quaternion.slerp_evaluate(q0, q1, t) (the only slerp it has)",
            "distance_euclidean": "quaternion.rotation_chordal_distance",
            "distance_intrinsic": "quaternion.rotation_intrinsic_distance / 2 (it gives the full angle)",
            "from_matrix": "quaternion.from_rotation_matrix, then the sign with w >= 0",
            "to_matrix": "quaternion.as_rotation_matrix (normalizes q)",
        }
        self.ops = {
            "negate": lambda c: {"out": arr(-Q(c["q"]))},
            "add": lambda c: {"out": arr(Q(c["q"]) + Q(c["p"]))},
            "sub": lambda c: {"out": arr(Q(c["q"]) - Q(c["p"]))},
            "scale": lambda c: {"out": arr(Q(c["q"]) * c["s"])},
            "conjugate": lambda c: {"out": arr(Q(c["q"]).conjugate())},
            "norm": lambda c: {"out": abs(Q(c["q"]))},
            "multiply": lambda c: {"out": arr(Q(c["q"]) * Q(c["p"]))},
            "normalize": lambda c: {"out": arr(Q(c["q"]).normalized())},
            "inverse": lambda c: {"out": arr(Q(c["q"]).inverse())},
            "exp": lambda c: {"out": arr(np.exp(Q(c["q"])))},
            "log": lambda c: {"out": arr(np.log(Q(c["q"])))},
            "power": lambda c: {"out": arr(Q(c["q"]) ** c["t"])},
            "power_quat": lambda c: {"out": arr(Q(c["q"]) ** Q(c["p"]))},
            "slerp": lambda c: {"out": arr(nq.slerp_evaluate(Q(c["q0"]), Q(c["q1"]), c["t"]))},
            "slerp_shortest": lambda c: {"out": arr(nq.slerp_evaluate(Q(c["q0"]), Q(c["q1"]), c["t"]))},
            "rotate": lambda c: {"out": nq.rotate_vectors(Q(c["q"]), np.asarray(c["v"]))},
            "to_matrix": lambda c: {"out": nq.as_rotation_matrix(Q(c["q"]))},
            "from_matrix": lambda c: {"out": _canonical(arr(nq.from_rotation_matrix(np.reshape(c["R"], (3, 3)))))},
            "from_rotvec": lambda c: {"out": arr(nq.from_rotation_vector(np.asarray(c["r"])))},
            "to_rotvec": lambda c: {"out": nq.as_rotation_vector(Q(c["q"]))},
            "distance_euclidean": lambda c: {"out": nq.rotation_chordal_distance(Q(c["q"]), Q(c["p"]))},
            "distance_intrinsic": lambda c: {"out": nq.rotation_intrinsic_distance(Q(c["q"]), Q(c["p"])) / 2},
        }


# ------------------------------------------------------------------------------ Eigen
def build_eigen_adapter(binary=EIGEN_BINARY, cxx=None):
    """Compile conformance/eigen_adapter against Debian's libeigen3-dev if stale."""
    if not (EIGEN_INCLUDE / "Eigen" / "Geometry").exists():
        raise VerifyError(f"Eigen headers not found in {EIGEN_INCLUDE}: apt-get install libeigen3-dev")
    binary = Path(binary)
    if binary.exists() and binary.stat().st_mtime >= EIGEN_SOURCE.stat().st_mtime:
        return binary
    binary.parent.mkdir(parents=True, exist_ok=True)
    cxx = cxx or "g++"
    cmd = [cxx, "-std=c++17", "-O2", "-Wall", "-Wextra", f"-I{EIGEN_INCLUDE}", str(EIGEN_SOURCE), "-o", str(binary)]
    try:
        p = subprocess.run(cmd, capture_output=True, text=True)
    except FileNotFoundError:
        raise VerifyError(f"C++ compiler {cxx!r} not found: apt-get install g++") from None
    if p.returncode != 0:
        raise VerifyError(f"{EIGEN_SOURCE}: does not compile: {p.stderr.strip().splitlines()[0]}")
    return binary


def _eigen_version():
    text = (EIGEN_INCLUDE / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_text()
    v = {}
    for k in ("WORLD", "MAJOR", "MINOR"):
        for line in text.splitlines():
            if line.startswith(f"#define EIGEN_{k}_VERSION"):
                v[k] = line.split()[-1]
    return ".".join(v.get(k, "?") for k in ("WORLD", "MAJOR", "MINOR"))


def eigen(with_jacobians=True):
    binary = build_eigen_adapter()
    return ProcessImplementation(
        [str(binary)],
        name=f"Eigen {_eigen_version()} (Quaterniond, via conformance/eigen_adapter)",
        with_jacobians=False,
        conventions={
            "order": "quatspec wxyz -> Quaterniond(w, x, y, z) (Eigen stores xyzw)",
            "product": "Hamilton (same)",
            "protocol": "stdin/stdout JSON lines",
            "jacobians": "none",
        },
        notes={
            "rotate": "q * v (_transformVector; assumes unit q)",
            "from_matrix": "Quaterniond(Matrix3d), then the sign with w >= 0",
            "to_axis_angle": "AngleAxisd(q)",
            "from_axis_angle": "Quaterniond(AngleAxisd(angle, axis))",
            "slerp": "q0.slerp(t, q1) (Eigen has only the shortest-path slerp)",
            "slerp_shortest": "q0.slerp(t, q1)",
            "distance_intrinsic": "q.angularDistance(p) / 2 (Eigen gives the full angle)",
        },
    )


ADAPTERS = {"rowan": Rowan, "scipy": Scipy, "numpy-quaternion": NumpyQuaternion, "eigen": eigen}


def get(name, with_jacobians=True):
    if name not in ADAPTERS:
        raise VerifyError(f"unknown adapter {name!r}; shipped: {', '.join(ADAPTERS)}")
    return ADAPTERS[name](with_jacobians=with_jacobians)


# --------------------------------------------------------------------------- report
UNUSUAL = ("non-unit", "zero")


def _tag_summary(failures):
    counts = {}
    for f in failures:
        for t in f.tags or ["untagged"]:
            counts[t] = counts.get(t, 0) + 1
    return ", ".join(f"{t} {n}" for t, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))


def _cell(v):
    if v.status == "not provided":
        return "not provided"
    worst = "inf" if v.worst_value == math.inf else f"{v.worst_value:.3g}"
    return f"{'PASS' if v.status == 'pass' else 'FAIL'} {v.passed}/{v.total} ({worst})"


def markdown_report(names=None, directory=None, show=8) -> str:
    import spec

    from .vectors import VECTOR_DIR

    directory = directory or VECTOR_DIR
    names = names or list(spec.OPS)
    runs = []
    for key in ADAPTERS:
        impl = get(key)
        try:
            runs.append((key, impl, verify(impl, names, directory)))
        finally:
            impl.close()
    out = [
        "# Conformance of other quaternion libraries to the quatspec vectors",
        "",
        "Generated by `python -m conformance.verify --report docs/conformance-report.md` "
        "(`make conformance-report`); do not edit by hand.",
        "",
        "Every library is checked against the same vectors as quatspec's own targets: the spec evaluated at "
        "60 digits and rounded once (`conformance/vectors/`).  A cell is PASS/FAIL, cases passed/total and "
        "the worst error in eps = 2^-52 of the case's scale (`inf`: a non-finite or refused answer).  "
        "The tolerance is the op's own (column tol).  Each adapter maps conventions only (component "
        "order, frame, half/full angle, from_matrix's sign); whatever the library computes is compared.  "
        "Cases with non-unit or zero quaternions are part of quatspec's contract; libraries that normalize "
        'or refuse them fail those cases, counted separately below as "non-unit/zero".',
        "",
        "## Summary",
        "",
    ]
    head = ["op", "tol"] + [impl.name.split(" (")[0] for _, impl, _ in runs]
    out.append("| " + " | ".join(head) + " |")
    out.append("|" + "|".join("---" for _ in head) + "|")
    for i, n in enumerate(names):
        row = [f"`{n}`", f"{spec.OPS[n].tolerance_eps:g}"] + [_cell(vs[i]) for _, _, vs in runs]
        out.append("| " + " | ".join(row) + " |")
    for _key, impl, verdicts in runs:
        out += [
            "",
            f"## {impl.name}",
            "",
            "Convention mapping: " + "; ".join(f"{k}: {v}" for k, v in impl.conventions.items()) + ".",
            "",
        ]
        if impl.notes:
            out += ["| op | mapped to |", "|---|---|"] + [f"| `{k}` | {v} |" for k, v in impl.notes.items()] + [""]
        failing = [v for v in verdicts if v.status == "fail"]
        if not failing:
            out.append("Every provided op passes.")
            continue
        out.append(
            "Failing ops (failing cases by tag; first failing cases listed; *unit-input failures* "
            "exclude the non-unit and zero cases):"
        )
        out.append("")
        for v in failing:
            unit = [f for f in v.failures if not set(f.tags) & set(UNUSUAL)]
            out.append(
                f"- **`{v.op}`**: {len(v.failures)} of {v.total} cases fail "
                f"({len(unit)} with unit inputs); by tag: {_tag_summary(v.failures)}."
            )
            shown = (unit or v.failures)[:show]
            ids = ", ".join(
                f"`{f.case}` ({f.what}, {'inf' if f.error_eps == math.inf else f'{f.error_eps:.3g}'} eps)"
                for f in shown
            )
            out.append(
                f"  First failing{' unit-input' if unit else ''} cases: {ids}"
                + (" ..." if len(unit or v.failures) > show else "")
                + "."
            )
            f = shown[0]
            got = f.got if isinstance(f.got, str) else "[" + ", ".join(f"{x:.17g}" for x in f.got) + "]"
            exp = "[" + ", ".join(f"{x:.17g}" for x in f.expected) + "]"
            ins = "; ".join(f"{k} = {v_!r}" for k, v_ in f.inputs.items())
            out.append(f"  `{f.case}`: inputs {ins}; expected {exp}; got {got}.")
    out += ["", "## Plain-text tables", ""]
    for _key, impl, verdicts in runs:
        out += [f"### {impl.name}", "", "```", table(verdicts), "```", ""]
    return "\n".join(out).rstrip() + "\n"
