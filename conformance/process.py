"""An implementation behind the line-oriented JSON protocol (docs/verify.md), in a child
process: any program (``--cmd``), verify's own workers for C files and Python libraries
(conformance.verify.worker), the Eigen adapter.

Isolation: every case has a deadline (``timeout`` seconds after the previous answer); a
child that dies (a crash names its signal), stops answering, answers too few or too many
lines, or exits with a nonzero status after answering is a :class:`VerifyError` naming
the program, the op and the case.  Requests are written while answers are read (one
thread, non-blocking pipes), so no pipe can fill up and deadlock.
"""

from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import tempfile
import time

from .errors import VerifyError
from .implementation import Answer

# what the first request of an op carries of its vector document; "function": a document of
# one function (<op>_with_tangent_jacobians), which verify's own workers look up by that name
HEADER_KEYS = ("inputs", "outputs", "jacobians", "tolerance_eps", "precision", "function")


def _signal_name(rc: int) -> str:
    try:
        return f"{signal.Signals(-rc).name}, signal {-rc}"
    except ValueError:
        return f"signal {-rc}"


class ProcessImplementation:
    """``argv`` speaking the protocol.  ``per_op``: one process per op (the documented
    behaviour for ``--cmd`` programs, which may read all of their input first) or one
    process for the whole run (verify's own workers).  ``extra``: fields added to every
    request (e.g. {"claim": ...})."""

    def __init__(
        self, argv, name=None, timeout=10.0, per_op=True, conventions=None, notes=None, claims=(), env=None, extra=None
    ):
        self.argv = list(argv)
        self.name = name or " ".join(self.argv)
        self.timeout = float(timeout)
        self.per_op = per_op
        self.conventions = conventions or {"protocol": "line-oriented JSON over stdin/stdout"}
        self.notes = notes or {}
        self.claims = list(claims)
        self.env = env
        self.extra = dict(extra or {})
        self._proc = None
        self._stderr = None
        self._headers_sent: set = set()
        if not per_op:
            self._start()  # a whole-run child starts now: its imports overlap verify's loading

    def with_extra(self, **fields):
        """The same program (and process) with more fields in every request."""
        view = ProcessImplementation.__new__(ProcessImplementation)
        view.__dict__ = self.__dict__.copy()
        view.extra = {**self.extra, **fields}
        view._owner = self
        return view

    # ------------------------------------------------------------------ process
    def _owner_of(self):
        return getattr(self, "_owner", self)

    def _start(self):
        owner = self._owner_of()
        owner._stderr = tempfile.TemporaryFile()
        try:
            owner._proc = subprocess.Popen(
                self.argv,
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=owner._stderr,
                env=self.env,
                start_new_session=True,  # so a timeout can stop the program and its children
            )
        except FileNotFoundError:
            raise VerifyError(f"{self.name}: cannot run {self.argv[0]!r} (not found)") from None
        except PermissionError:
            raise VerifyError(f"{self.name}: cannot run {self.argv[0]!r} (not executable)") from None
        owner._headers_sent = set()
        os.set_blocking(owner._proc.stdin.fileno(), False)
        return owner._proc

    def _kill(self):
        owner = self._owner_of()
        p = owner._proc
        if p is not None and p.poll() is None:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                p.kill()
            p.wait()

    def _stderr_tail(self) -> str:
        f = self._owner_of()._stderr
        if f is None:
            return ""
        f.seek(0)
        lines = f.read().decode(errors="replace").strip().splitlines()
        return lines[-1].strip() if lines else ""

    def _died(self, op, case, answered, total):
        """The error for a child that closed its output before answering everything."""
        p = self._owner_of()._proc
        try:
            rc = p.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self._kill()
            rc = p.returncode
        tail = self._stderr_tail()
        where = f"{self.name}: {op}, case {case!r}"
        if rc is not None and rc < 0:
            return VerifyError(f"{where}: crashed ({_signal_name(rc)})" + (f": {tail}" if tail else ""))
        if rc:
            return VerifyError(f"{where}: the program failed (exit status {rc}" + (f": {tail})" if tail else ")"))
        return VerifyError(f"{where}: the program exited after answering {answered} of {total} requests")

    def _exchange(self, op, ids, payload: bytes, close_after_writing: bool) -> list:
        """Write payload, read one answer line per id, with a deadline per case."""
        p = self._owner_of()._proc
        sel = selectors.DefaultSelector()
        sel.register(p.stdout, selectors.EVENT_READ)
        writing = bool(payload)
        if writing:
            sel.register(p.stdin, selectors.EVENT_WRITE)
        elif close_after_writing:
            p.stdin.close()
        written, buf = 0, b""
        answers: list = []
        stdin_fd = p.stdin.fileno()
        deadline = time.monotonic() + self.timeout
        try:
            while len(answers) < len(ids):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    self._kill()
                    raise VerifyError(
                        f"{self.name}: {op}, case {ids[len(answers)]!r}: no answer within {self.timeout:g} s (timeout)"
                    )
                for key, _ in sel.select(remaining):
                    if key.fd == stdin_fd:
                        try:
                            written += os.write(stdin_fd, payload[written : written + 65536])
                        except BrokenPipeError:  # the program stopped reading: see what it answers
                            written = len(payload)
                        if written >= len(payload):
                            sel.unregister(p.stdin)
                            writing = False
                            if close_after_writing:
                                p.stdin.close()
                        continue
                    chunk = os.read(p.stdout.fileno(), 65536)
                    if not chunk:
                        raise self._died(op, ids[len(answers)], len(answers), len(ids))
                    buf += chunk
                    *lines, buf = buf.split(b"\n")
                    if lines:
                        answers += [ln.decode(errors="replace") for ln in lines]
                        deadline = time.monotonic() + self.timeout
        finally:
            sel.close()
        if len(answers) > len(ids) or buf.strip():
            self._kill()
            raise VerifyError(f"{self.name}: {op}: answered more lines than the {len(ids)} requests")
        if writing:  # answered everything before reading all of it: fine, stop writing
            if close_after_writing and not p.stdin.closed:
                p.stdin.close()
        return answers

    def _finish(self, op):
        """After an op's answers (one process per op): no more output, exit status 0."""
        p = self._owner_of()._proc
        if not p.stdin.closed:
            p.stdin.close()
        deadline = time.monotonic() + self.timeout
        rest = b""
        os.set_blocking(p.stdout.fileno(), True)
        sel = selectors.DefaultSelector()
        sel.register(p.stdout, selectors.EVENT_READ)
        try:
            while True:
                remaining = deadline - time.monotonic()
                if remaining <= 0 or not sel.select(remaining):
                    self._kill()
                    raise VerifyError(
                        f"{self.name}: {op}: the program did not exit within {self.timeout:g} s of its last answer"
                    )
                chunk = os.read(p.stdout.fileno(), 65536)
                if not chunk:
                    break
                rest += chunk
        finally:
            sel.close()
        try:
            rc = p.wait(timeout=max(deadline - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            self._kill()
            raise VerifyError(
                f"{self.name}: {op}: the program did not exit within {self.timeout:g} s of its last answer"
            ) from None
        self._release(p)
        if rest.strip():
            raise VerifyError(f"{self.name}: {op}: answered more lines than requests")
        if rc < 0:
            raise VerifyError(f"{self.name}: {op}: crashed after answering ({_signal_name(rc)})")
        if rc:
            tail = self._stderr_tail()
            raise VerifyError(
                f"{self.name}: {op}: the program exited with status {rc} after answering"
                + (f" ({tail})" if tail else "")
            )
        self._owner_of()._proc = None

    # ---------------------------------------------------------------- protocol
    def run(self, doc, inputs, jacobians=True):
        op = doc["op"]
        ids = [c["id"] for c in doc["cases"]]
        owner = self._owner_of()
        if owner._proc is None or owner._proc.poll() is not None:
            self._start()
        lines = []
        for case in doc["cases"]:  # their inputs as the vector file writes them: JSON-ready
            req = {"op": op, "case": case["id"], "inputs": case["inputs"], "jacobians": jacobians, **self.extra}
            if op not in owner._headers_sent:
                req["header"] = {k: doc[k] for k in HEADER_KEYS if k in doc}
                owner._headers_sent.add(op)
            lines.append(json.dumps(req, separators=(",", ":")))
        if self.per_op:
            raw = self._exchange(op, ids, self._payload(lines), close_after_writing=True)
            self._finish(op)
            return self._answers(op, ids, raw)
        # verify's own workers provide an op for every case or for none: ask one case first
        first = self._answers(op, ids[:1], self._exchange(op, ids[:1], self._payload(lines[:1]), False))
        if first is None or len(ids) == 1:
            return first
        return first + self._answers(op, ids[1:], self._exchange(op, ids[1:], self._payload(lines[1:]), False), True)

    @staticmethod
    def _payload(lines) -> bytes:
        return ("\n".join(lines) + "\n").encode() if lines else b""

    def _answers(self, op, ids, raw, provided=False):
        """Answers of raw lines; None if every one is not_provided (and ``provided`` is not
        already known)."""
        results, not_provided = [], 0
        for cid, line in zip(ids, raw):
            where = f"{self.name}: {op}, case {cid!r}"
            try:
                r = json.loads(line)
            except json.JSONDecodeError as exc:
                raise VerifyError(f"{where}: response is not JSON ({exc.msg}): {line[:60]!r}") from None
            if not isinstance(r, dict):
                raise VerifyError(f"{where}: response is not a JSON object: {line[:60]!r}")
            if r.get("not_provided"):
                not_provided += 1
                results.append(Answer(error="not provided for this case"))
            elif "error" in r:
                results.append(Answer(error=str(r["error"])))
            elif "outputs" in r:
                results.append(Answer(r["outputs"], r.get("jacobians") or {}))
            else:
                raise VerifyError(f"{where}: response has none of outputs, error, not_provided: {line[:60]!r}")
        if results and not_provided == len(results) and not provided:
            return None
        return results

    def _release(self, p):
        for f in (p.stdin, p.stdout):
            if f is not None and not f.closed:
                f.close()

    def close(self):
        """End the process of a whole-run child: its exit status must be 0."""
        owner = self._owner_of()
        p = owner._proc
        owner._proc = None
        if p is None:
            return
        if p.poll() is None:
            try:
                if not p.stdin.closed:
                    p.stdin.close()
                rc = p.wait(timeout=self.timeout)
            except (subprocess.TimeoutExpired, BrokenPipeError, OSError):
                self._kill()
                rc = p.returncode
        else:
            rc = p.returncode
        self._release(p)
        if rc:
            what = f"crashed ({_signal_name(rc)})" if rc < 0 else f"exited with status {rc}"
            tail = self._stderr_tail()
            raise VerifyError(f"{self.name}: {what} at the end of the run" + (f" ({tail})" if tail else ""))

    def abort(self):
        """Stop the child without judging its exit (after another error)."""
        self._kill()
        owner = self._owner_of()
        if owner._proc is not None:
            self._release(owner._proc)
        owner._proc = None
