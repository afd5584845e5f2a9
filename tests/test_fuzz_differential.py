"""fuzz/differential.py compares the C (through ctypes) with the pure-NumPy code, never the
C with itself through the package's compiled path, and reports a disagreement."""

import pytest

import quatspec
from conformance import adapters
from fuzz import differential
from quatspec import _native


def test_numpy_side_is_the_pure_path(monkeypatch, c_library):
    def compiled_path_used(*args, **kwargs):
        raise AssertionError("the differential fuzz ran the package's compiled path")

    lib = _native.load(c_library)
    assert lib is not None
    monkeypatch.setattr(_native, "run", compiled_path_used)
    with _native.using(lib):  # the compiled path is the default here; the fuzz must not take it
        assert differential.run(0.3, 0, out=lambda *_: None) == 0


def test_a_wrong_numpy_result_is_a_mismatch(monkeypatch):
    real = quatspec.rotation.rotate

    def slightly_wrong(q, v):
        return real(q, v) * (1 + 1e-10)

    monkeypatch.setattr(quatspec, "rotate", slightly_wrong)
    lines = []
    bad = differential.run(0.5, 1, out=lines.append, ops=["rotate"])  # only rotate: a loaded machine still calls it
    assert bad > 0 and any("MISMATCH rotate" in ln for ln in lines), lines[-3:]


@pytest.fixture(autouse=True)
def _library_built(c_library, monkeypatch):
    # the C side: the library built from the checked-in source
    monkeypatch.setattr(differential, "CLibrary", lambda: adapters.CLibrary(c_library))
