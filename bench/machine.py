"""The machine a result came from: CPU, compilers, library versions."""

from __future__ import annotations

import importlib.metadata as md
import os
import platform
import subprocess


def _first_line(cmd):
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=False).stdout.splitlines()[0].strip()
    except (OSError, IndexError):
        return "not found"


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def eigen_version(include="/usr/include/eigen3") -> str:
    path = os.path.join(include, "Eigen/src/Core/util/Macros.h")
    try:
        text = open(path).read()
    except OSError:
        return "not found"
    v = []
    for key in ("EIGEN_WORLD_VERSION", "EIGEN_MAJOR_VERSION", "EIGEN_MINOR_VERSION"):
        for line in text.splitlines():
            if line.startswith(f"#define {key} "):
                v.append(line.split()[2])
    return ".".join(v)


def version(dist) -> str:
    try:
        return md.version(dist)
    except md.PackageNotFoundError:
        return "not installed"


def describe(compilers=(("gcc", "g++"), ("clang", "clang++"))) -> dict:
    out = {
        "CPU": f"{cpu_model()} ({os.cpu_count()} logical CPUs)",
        "OS": f"{platform.system()} {platform.release()} {platform.machine()}",
    }
    for cc, cxx in compilers:
        out[f"{cc} / {cxx}"] = f"{_first_line([cc, '--version'])} / {_first_line([cxx, '--version'])}"
    return out | {
        "valgrind": _first_line(["valgrind", "--version"]),
        "Eigen": eigen_version(),
        "Python": platform.python_version(),
        "numpy": version("numpy"),
        "rowan": version("rowan"),
        "scipy": version("scipy"),
        "numpy-quaternion": version("numpy-quaternion"),
        "casadi": version("casadi"),
        "liecasadi": version("liecasadi"),
        "sympy": version("sympy"),
    }
