"""Compiled C shared by the tests (not a test module): each source is compiled once per
session per (compiler, flags), and every test that needs that object links the same one.

generated/c/quatspec.c is 2.7 MB; one gcc -O2 compile of it takes half a minute on the
2-core machine the suite is measured on, and the tests used to compile it with the same
flags about ten times over (the shared library of the NumPy tests, the conformance runner,
the target checks, the warning checks...).  Now:

- :func:`compile_object` compiles one source with the given flags, once; its stderr is kept
  for the tests that check there is none (tests/test_c_build.py);
- :func:`shared` and :func:`executable` link such objects (linking takes a fraction of a
  second), so the library built for the warning check at -O2 is the one the NumPy tests
  load and the conformance runner links;
- :func:`prefetch` compiles what the collected tests will need in a background thread
  while the tests run (a compiler is its own process), in the order the tests need it,
  and runs the long jobs (a cold generation, a wheel) in another; a test that needs an
  object not yet started compiles it itself.

Only the flags make two objects the same: every library object here is compiled with
``-fPIC`` (position-independent code links into an executable too) and ``-I`` of the
source's own directory.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import signal
import subprocess
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GEN_C = ROOT / "generated" / "c"
STRICT = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Wshadow",
    "-Wdouble-promotion",
    "-Wconversion",
    "-Wcast-qual",
    "-Wstrict-prototypes",
    "-Werror",
]
# AddressSanitizer + UBSan as the Makefile's c-runner-sanitize builds it
SANITIZE = ["-O1", "-g", "-fno-omit-frame-pointer", "-fsanitize=address,undefined", "-fno-sanitize-recover=all"]

_DIR = Path(tempfile.mkdtemp(prefix="quatspec-test-objects-"))


def directory() -> Path:
    """Where this session's objects go (conftest removes it at the end)."""
    return _DIR


_live: set = set()


def run(cmd, *, capture_output=False, check=False, **kw) -> subprocess.CompletedProcess:
    """subprocess.run for the background's commands: each in its own process group, which
    the end of the session kills if it is still running (a prefetch no test asked for)."""
    if capture_output:
        kw.update(stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    with subprocess.Popen([str(c) for c in cmd], start_new_session=True, **kw) as proc:
        _live.add(proc)
        try:
            out, err = proc.communicate()
        finally:
            _live.discard(proc)
    res = subprocess.CompletedProcess(proc.args, proc.returncode, out, err)
    if check:
        res.check_returncode()
    return res


@dataclass(frozen=True)
class Compiled:
    path: Path
    returncode: int
    stderr: str

    def ok(self) -> Path:
        assert self.returncode == 0, self.stderr
        return self.path


class _Once:
    """A computation run once, by whichever thread asks first (the others wait for it)."""

    def __init__(self, fn, long=False):
        self.fn = fn
        self.long = long  # a long job: it goes to the background before the compiles
        self.lock = threading.Lock()
        self.done = False
        self.value = None
        self.error: BaseException | None = None

    def get(self):
        with self.lock:
            if not self.done:
                try:
                    self.value = self.fn()
                except BaseException as exc:  # re-raised in every thread that asks
                    self.error = exc
                self.done = True
        if self.error is not None:
            raise self.error
        return self.value


_jobs: dict = {}
_jobs_lock = threading.Lock()


def _job(key, fn) -> _Once:
    with _jobs_lock:
        if key not in _jobs:
            _jobs[key] = _Once(fn)
        return _jobs[key]


def _name(*parts) -> str:
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:16]


def library_flags(opt="-O2", include=GEN_C) -> list:
    """The strict flags, an optimization level, -fPIC and -I of the sources' directory."""
    return [*STRICT, opt, "-fPIC", f"-I{include}"]


# The portable build: the C a compiler without GCC's vector extensions, or a C library
# without sincos, gets (quatspec.h's "Compiler flags": the scalar code and two calls).  The
# two options change disjoint code (tests/test_c_sincos.py checks that no sincos call is in
# a two-lane block), so this one build checks each against the default build: the same
# bits (tests/test_c_vector.py, tests/test_c_sincos.py), warning-free (tests/test_c_build.py).
PORTABLE = ("-DQUATSPEC_NO_VECTOR", "-DQUATSPEC_NO_SINCOS")
PORTABLE_FLAGS = (*library_flags(), *PORTABLE)


# The build cells the C is checked in, each compiled once: warning-free in
# tests/test_c_build.py, over every vector in tests/test_conformance_c_runner.py.  Each
# compiler at -O2 and at -O3 -march=native (the flags users build with), with FMA
# contraction as the compiler defaults to it (off: gcc's default in ISO C modes, and
# clang's "on" is turned off by the source's STDC FP_CONTRACT pragma) and with
# -ffp-contract=fast (gcc's default in its GNU modes; clang then ignores the STDC pragma,
# and the source's "fp exceptions(maytrap)" is what keeps it from fusing).  A cell's flags
# are library_flags's plus the cell's, so the gcc -O2 cell is the session's library.  Where the compiler at those flags has no FMA instruction to contract
# into (x86-64 at -O2: FMA is not in its baseline), the fast cell is the default cell's
# machine code and is not compiled again.
def _has_fma(cc, opt) -> bool:
    """Whether ``cc`` with ``opt`` targets an FMA instruction (its predefined macros)."""
    if shutil.which(cc) is None:
        return True  # the cell stays, and its test says the compiler is missing
    res = subprocess.run([cc, *opt, "-dM", "-E", "-"], input="", capture_output=True, text=True)
    return any(m in res.stdout for m in ("__FP_FAST_FMA ", "__FMA__", "__ARM_FEATURE_FMA"))


CELLS = {
    " ".join((cc, *opt, *contract)): (cc, (*STRICT, *opt, *contract, "-fPIC", f"-I{GEN_C}"))
    for cc in ("gcc", "clang")
    for opt in (("-O2",), ("-O3", "-march=native"))
    for contract in ((), ("-ffp-contract=fast",))
    if not contract or _has_fma(cc, opt)
}


def _compiler(cc) -> str:
    """The compiler's real file (cc and gcc are often one program: one object, not two)."""
    found = shutil.which(cc)
    return os.path.realpath(found) if found else cc


def _compile_job(cc, flags, source):
    source = Path(source)
    flags = tuple(flags)

    def compile_it():
        out = _DIR / f"{source.stem}-{cc}-{_name(cc, flags, str(source))}.o"
        res = run([cc, *flags, "-c", str(source), "-o", str(out)], capture_output=True, text=True)
        return Compiled(out, res.returncode, res.stderr)

    return _job(("compile", _compiler(cc), flags, str(source)), compile_it)


def compile_object(cc, flags, source) -> Compiled:
    """``source`` compiled with ``cc flags -c``, once per session."""
    return _compile_job(cc, flags, source).get()


def _link(cc, flags, sources, link, kind):
    parts = [s if isinstance(s, tuple) else (flags, s) for s in sources]
    objects = [compile_object(cc, f, s).ok() for f, s in parts]
    sanitizers = dict.fromkeys(f for fs, _ in parts for f in fs if f.startswith("-fsanitize"))
    head = ["-shared"] if kind == "shared" else []
    key = (kind, _compiler(cc), tuple(map(str, objects)), tuple(link))

    def link_it():
        out = _DIR / (f"lib{_name(*key)}.so" if kind == "shared" else f"exe-{_name(*key)}")
        cmd = [cc, *head, *sanitizers, *map(str, objects), *link, "-lm"]
        res = run([*cmd, "-o", str(out)], capture_output=True, text=True)
        assert res.returncode == 0, res.stderr
        return out

    return _job(key, link_it).get()


def shared(cc, flags, sources, link=()) -> Path:
    """The sources' objects (:func:`compile_object`) linked into a shared library."""
    return _link(cc, tuple(flags), sources, tuple(link), "shared")


def executable(cc, flags, sources, link=()) -> Path:
    """The sources' objects (:func:`compile_object`) linked into an executable; a source
    given as ``(its flags, source)`` is compiled with those instead."""
    return _link(cc, tuple(flags), sources, tuple(link), "exe")


def copy_to(path: Path, out: Path) -> Path:
    """A private copy of a shared artifact, for a test that wants its own file."""
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(path.read_bytes())
    out.chmod(path.stat().st_mode)
    return out


# ------------------------------------------------------------------------ the background
# Two queues, each worked by its own thread: the long jobs (a cold generation, a wheel) and
# the compiles, in the order the tests need them.  With the tests that makes three
# processes on the two cores the suite is measured on: each core has work to the end of
# the session, where one queue for both left a core idle for minutes (the long jobs ran
# first, so the tests compiled for themselves, and the queue ran dry before the tests did).
_queues: dict = {True: [], False: []}  # long -> its queue
_threads: dict = {}  # long -> the thread working its queue


def _work(queue) -> None:
    while queue:
        job = queue.pop(0)
        try:
            job.get()
        except BaseException:  # noqa: S110 - the test that needs it sees the error
            pass


def job(key, fn, long=True) -> _Once:
    """A session-wide computation (e.g. a subprocess a test waits for) that a module can
    list in its ``PREFETCH`` to have it run in the background; ``.get()`` gives its value.
    A long one goes to the queue of long jobs, else it joins the compiles."""
    once = _job(("job", key), fn)
    once.long = long
    return once


def prefetch(wanted) -> None:
    """Run ``wanted`` (compiles as (cc, flags, source), or :func:`job` objects; in the order
    the tests need them) in the background.  Errors are kept and raised in the test that
    asks for the result; a test that needs one not started yet runs it itself."""
    for w in wanted:
        once = w if isinstance(w, _Once) else _compile_job(*w)
        _queues[once.long].append(once)
    for long, queue in _queues.items():
        if queue and long not in _threads:
            name = "quatspec-prefetch-" + ("long-jobs" if long else "compiles")
            _threads[long] = threading.Thread(target=_work, args=(queue,), name=name, daemon=True)
            _threads[long].start()


def stop_prefetch() -> None:
    """Drop what is not started yet, kill what is still running (session end: no test is
    waiting for it) and wait for the background threads."""
    for queue in _queues.values():
        queue.clear()
    for proc in list(_live):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    for thread in _threads.values():
        thread.join()
