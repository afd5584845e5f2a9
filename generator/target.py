"""The Target description: everything the rest of the project needs to know about a target.

A target is one folder ``generator/targets/<name>/`` whose package defines ``TARGET``, a
:class:`Target`.  The generator discovers the folders, renders each target into
``generated/<out_dir>/`` and writes ``generated/targets.json`` (every description as data)
and ``generated/targets.mk`` (the Makefile rules that build the compiled targets).  Nothing
else lists targets: the conformance runners, the parametrized tests, the generated-files
test, the Makefile and the README's conformance columns all read ``generated/targets.json``
(conformance/ never imports the generator; it reads the generated description).
"""

from __future__ import annotations

import importlib
import json
import pkgutil
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

from spec.vocabulary import RANGES

from .printing import LICENSE_ID, license_line

# How a conformance runner loads a target; each kind has one generic loader in conformance/:
#   c-abi          a shared library through ctypes: {"library", "prefix", "scalar"}
#   c-runner       the standalone C runner built against the target's dispatch table: {"exe"}
#   python-numpy   the NumPy package: {"module", "path": "native" | "pure"}
#   python-casadi  the CasADi package, numeric evaluation: {"module", "graph": "SX" | "MX"}
#   cmd            a program speaking quatspec-verify's --cmd protocol (docs/verify.md),
#                  one process for the whole run: {"exe"}
# (written here and in conformance/adapters.py's LOADERS, c-runner aside: generator/ and
# conformance/ may not import each other, and tests/test_targets_conform.py checks the two agree)
CHECK_KINDS = ("c-abi", "c-runner", "python-numpy", "python-casadi", "cmd")

# What a target's code is exact on: "full" = every input (the conformance vectors all
# apply); "ordinary" = the ordinary range only (cases tagged "full-range" are reported
# out of range for it, never as passed).  See docs/design.md, "Declared range".


@dataclass(frozen=True)
class Package:
    """What a target renders a catalog as: quatspec's own package (:data:`QUATSPEC`), or a
    standalone one made from a user's spec module or a subset of the catalog (``python -m
    generator --spec FILE`` / ``--op NAME``, generator/package.py).  The texts are what the
    generated files say about themselves."""

    name: str = "quatspec"  # the Python package, and the C header's stem
    title: str = "unit quaternions for SO(3), generated from one symbolic spec"
    source: str = "spec/"  # what the files are generated from
    group_source: str = "spec/{group}.py"  # ... per group (module)
    sources: tuple = ()  # (group, source) for groups that are not quatspec's (a user's module)
    regenerate: str = "Regenerate with `make generate` after editing the spec."
    prefix: str = "qs_"  # of the C functions (and of the NumPy package's batch kernels)
    native: bool = True  # the NumPy package looks for its compiled C batch library
    own: bool = True  # quatspec's own package (its test suite's claims apply)

    def source_of(self, group: str) -> str:
        return dict(self.sources).get(group) or self.group_source.format(group=group)


QUATSPEC = Package()


@dataclass(frozen=True)
class Check:
    """One way of checking the target against the vectors (one conformance column)."""

    id: str
    kind: str
    params: dict = field(default_factory=dict)


@dataclass(frozen=True)
class CBuild:
    """A C library built from generated sources (by generated/targets.mk)."""

    sources: tuple  # generated/... .c files compiled into the library
    headers: tuple  # generated/... .h files they depend on (installed with the library)
    library: str  # library base name: build/<out_dir>/lib<library>.{a,so}
    runner_sources: tuple = ()  # generated/... sources linked into the C conformance runner


@dataclass(frozen=True)
class Target:
    name: str
    title: str  # one line, for tables and docs
    language: str  # "c" or "python"
    out_dir: str  # under generated/
    scalar: str  # "float64" or "float32"
    covers: str  # "full" or "ordinary", see RANGES
    header_suffixes: tuple  # suffixes of generated files that carry the GENERATED header
    checks: tuple  # Check, one per conformance column
    render: Callable = field(repr=False, compare=False)  # (catalog) -> {path under generated/: text}
    c_build: CBuild | None = None
    requires: tuple = ()  # Python distributions (or "cc") needed to build/use it
    # (op, jac) -> how a user calls the op in this target, for docs/reference/ (optional)
    signature: Callable | None = field(default=None, repr=False, compare=False)
    # (catalogs, conventions, Package, scalar) -> {path under DIR: text}: the target's part
    # of a standalone package (python -m generator --spec/--op, generator/package.py);
    # ``catalogs`` maps a spec.vocabulary.Format to the catalog lowered for it, ``scalar`` is
    # "double" or "float" (C); None: the target makes no standalone packages
    package: Callable | None = field(default=None, repr=False, compare=False)

    def describe(self) -> dict:
        d = asdict(self)
        d.pop("render")
        d.pop("signature")
        d.pop("package")
        return d


def discover() -> list[Target]:
    """Every target folder under generator/targets, in name order."""
    from . import targets

    found = []
    for info in sorted(pkgutil.iter_modules(targets.__path__), key=lambda m: m.name):
        if not info.ispkg:
            continue
        mod = importlib.import_module(f"{targets.__name__}.{info.name}")
        t = getattr(mod, "TARGET", None)
        if t is None:
            raise TypeError(f"generator/targets/{info.name}: no TARGET (see generator/target.py)")
        if t.name != info.name:
            raise TypeError(f"generator/targets/{info.name}: TARGET.name is {t.name!r}")
        for c in t.checks:
            if c.kind not in CHECK_KINDS:
                raise TypeError(f"target {t.name}: check {c.id!r} has unknown kind {c.kind!r}")
        if t.covers not in RANGES:
            raise TypeError(f"target {t.name}: covers must be one of {RANGES}")
        found.append(t)
    return found


def targets_json(targets) -> str:
    body = {
        "about": "GENERATED by quatspec's generator from generator/targets/*/; DO NOT EDIT.",
        "license": f"SPDX-License-Identifier: {LICENSE_ID}",
        "targets": [t.describe() for t in targets],
    }
    return json.dumps(body, indent=2) + "\n"


def targets_mk(targets) -> str:
    """Makefile rules for every target with a C build (included by the Makefile)."""
    lines = [
        license_line("#"),
        "# generated/targets.mk: GENERATED by quatspec's generator from generator/targets/*/; DO NOT EDIT.",
        "# Included by the Makefile: one static and one shared library per C target, and the",
        "# standalone conformance runner linked against it.  CSTD, CFLAGS, CC come from the Makefile.",
        "",
    ]
    libs, runners = [], []
    for t in targets:
        b = t.c_build
        if b is None:
            continue
        bdir = f"build/{t.out_dir}"
        objs = []
        for src in b.sources:
            obj = f"{bdir}/{src.rsplit('/', 1)[-1][:-2]}.o"
            objs.append(obj)
            lines += [
                f"{obj}: {src} {' '.join(b.headers)}",
                "\t@mkdir -p $(dir $@)",
                "\t$(CC) $(CSTD) $(CFLAGS) -fPIC -c $< -o $@",
                "",
            ]
        a, so = f"{bdir}/lib{b.library}.a", f"{bdir}/lib{b.library}.so"
        lines += [f"{a}: {' '.join(objs)}", "\tar rcs $@ $^", ""]
        # SONAME lib<name>.so.$(QS_SOVERSION): QS_SOVERSION from generated/install.mk
        soname = f"-Wl,-soname,lib{b.library}.so.$(QS_SOVERSION)"
        lines += [
            f"{so}: {' '.join(objs)} generated/install.mk",
            f"\t$(CC) -shared {soname} -o $@ $(filter %.o,$^) -lm",
            "",
        ]
        libs += [a, so]
        if b.runner_sources:
            exe = next(c.params["exe"] for c in t.checks if c.kind == "c-runner")
            srcs = " ".join(("conformance/c_runner/runner.c",) + b.runner_sources)
            hdrs = " ".join(b.headers + tuple(s[:-2] + ".h" for s in b.runner_sources))
            lines += [
                f"{exe}: {srcs} {hdrs} {a}",
                f"\t$(CC) $(CSTD) $(CFLAGS) -I{'generated/' + t.out_dir} {srcs} {a} -lm -o $@",
                "",
            ]
            runners.append(exe)
    lines += [f"TARGET_LIBRARIES := {' '.join(libs)}", f"TARGET_RUNNERS := {' '.join(runners)}", ""]
    return "\n".join(lines)
