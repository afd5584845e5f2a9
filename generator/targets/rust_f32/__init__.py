"""Rust, f32: the crate's module ``quatspec::f32`` (generated/rust/src/f32/), the rust
target's printer and templates with f32 types and float32 literals, lowered for float32 as
the C float target is, and judged against the float32 vectors.  Its runner is the crate's
second binary, quatspec-conformance-f32 (built with the crate)."""

from __future__ import annotations

from ...target import Check, Target
from ..rust import F32, OUT_DIR, RUNNER, declarations, render_flavour

TARGET = Target(
    name="rust_f32",
    title="Rust, f32 (quatspec::f32)",
    language="rust",
    out_dir=OUT_DIR,
    scalar="float32",
    covers="full",
    header_suffixes=(".rs",),
    checks=(Check("rust_f32", "cmd", {"exe": f"build/{OUT_DIR}/release/{RUNNER}-f32"}),),
    render=lambda catalog, conventions: render_flavour(catalog, conventions, F32),
    signature=lambda op, jac: declarations(op, jac, "f32"),
    requires=("cargo",),
)
