"""Project metadata the generated files carry: the version, from pyproject.toml only."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

PYPROJECT = Path(__file__).resolve().parent.parent / "pyproject.toml"


def version() -> str:
    """pyproject.toml's [project].version: the one place the version is written."""
    v = tomllib.loads(PYPROJECT.read_text())["project"]["version"]
    if not re.fullmatch(r"\d+\.\d+\.\d+", v):
        raise ValueError(f"pyproject.toml: version {v!r} is not MAJOR.MINOR.PATCH")
    return v


def soversion(v: str | None = None) -> str:
    """The ABI version in the shared libraries' SONAME (lib<name>.so.<soversion>): the major
    version, or "0.MINOR" while the major is 0 (every 0.x release may change the ABI).
    CMakeLists.txt applies the same rule (a test compares the two builds' SONAMEs)."""
    major, minor, _ = (v or version()).split(".")
    return f"0.{minor}" if major == "0" else major
