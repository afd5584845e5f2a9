"""Eigen 3.4's Quaterniond through the C++ program conformance/eigen_adapter (it speaks
the stdin/stdout protocol of docs/verify.md), built against Debian's libeigen3-dev."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

from ..contract import contract
from ..errors import VerifyError
from ..process import ProcessImplementation

HERE = Path(__file__).resolve().parent.parent
SOURCE = HERE / "eigen_adapter" / "eigen_adapter.cpp"
# build/ of the repository; a user cache directory for an installed conformance package
_REPO = HERE.parent
_CACHE = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "quatspec"
BINARY = (_REPO / "build" if (_REPO / "Makefile").exists() else _CACHE) / "eigen_adapter"
INCLUDE = Path("/usr/include/eigen3")


class Eigen:
    title = "Eigen"
    conventions = {
        "order": "quatspec wxyz -> Quaterniond(w, x, y, z) (Eigen stores xyzw)",
        "product": "Hamilton (same)",
        "protocol": "stdin/stdout JSON lines",
        "jacobians": "none",
    }
    notes = {
        "rotate": "q * v (_transformVector; assumes unit q)",
        "from_matrix": "Quaterniond(Matrix3d) (either sign: compared up to q ~ -q)",
        "to_axis_angle": "AngleAxisd(q)",
        "from_axis_angle": "Quaterniond(AngleAxisd(angle, axis))",
        "slerp": "not provided: Eigen's only slerp, q0.slerp(t, q1), takes the shortest path (slerp_shortest)",
        "slerp_shortest": "q0.slerp(t, q1)",
        "distance_intrinsic": "q.angularDistance(p) / 2 (Eigen gives the full angle)",
    }
    claims: list = []
    # Eigen's documentation: toRotationMatrix, _transformVector (q * v) and angularDistance
    # take unit quaternions ("the quaternion is required to be normalized"); Quaterniond(R)
    # takes a rotation matrix; slerp's t is in [0, 1]; AngleAxisd(q)'s angle is in [0, pi];
    # nothing on NaN or inf
    contract = contract(
        "Eigen 3.4 Geometry module documentation (Quaternion, AngleAxis)",
        nonfinite="undefined",
        sign="either",
        ops={
            **{op: {"inputs": "unit"} for op in ("rotate", "to_matrix", "from_matrix", "distance_intrinsic")},
            "to_axis_angle": {"inputs": "normalizes"},
            "slerp_shortest": {"inputs": "unit", "t": (0, 1)},
        },
    )

    @classmethod
    def installed(cls) -> bool:
        return (INCLUDE / "Eigen" / "Geometry").exists() and SOURCE.exists()

    @classmethod
    def require(cls):
        if not (INCLUDE / "Eigen" / "Geometry").exists():
            raise VerifyError(f"Eigen headers not found in {INCLUDE}: apt-get install libeigen3-dev")
        if not SOURCE.exists():
            raise VerifyError(f"{SOURCE}: the Eigen adapter's source is not part of this installation")

    @classmethod
    def version(cls) -> str:
        text = (INCLUDE / "Eigen" / "src" / "Core" / "util" / "Macros.h").read_text()
        v = {}
        for k in ("WORLD", "MAJOR", "MINOR"):
            for line in text.splitlines():
                if line.startswith(f"#define EIGEN_{k}_VERSION"):
                    v[k] = line.split()[-1]
        return ".".join(v.get(k, "?") for k in ("WORLD", "MAJOR", "MINOR"))

    @classmethod
    def display_name(cls) -> str:
        return f"Eigen {cls.version()} (Quaterniond, via conformance/eigen_adapter)"

    @classmethod
    def build(cls, binary=BINARY, cxx="g++"):
        """Compile conformance/eigen_adapter if its binary is missing or stale."""
        cls.require()
        binary = Path(binary)
        if binary.exists() and binary.stat().st_mtime >= SOURCE.stat().st_mtime:
            return binary
        binary.parent.mkdir(parents=True, exist_ok=True)
        cmd = [cxx, "-std=c++17", "-O2", "-Wall", "-Wextra", f"-I{INCLUDE}", str(SOURCE), "-o", str(binary)]
        try:
            p = subprocess.run(cmd, capture_output=True, text=True)
        except FileNotFoundError:
            raise VerifyError(f"C++ compiler {cxx!r} not found: apt-get install g++") from None
        if p.returncode != 0:
            raise VerifyError(f"{SOURCE}: does not compile: {(p.stderr.strip().splitlines() or ['?'])[0]}")
        return binary

    @classmethod
    def implementation(cls, key, timeout):
        impl = ProcessImplementation(
            [str(cls.build())],
            name=cls.display_name(),
            timeout=timeout,
            per_op=True,
            conventions=cls.conventions,
            notes=cls.notes,
        )
        impl.contract = cls.contract
        return impl


ADAPTER = Eigen
