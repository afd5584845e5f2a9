"""An implementation behind the line-oriented JSON protocol (docs/verify.md), in a child
process: any program (``--cmd``), verify's own workers for C files and Python libraries
(conformance.verify.worker), the Eigen adapter.

Isolation: every case has a deadline (``timeout`` seconds after the previous answer).  A
child that dies before answering every request (a signal, any exit status) crashed at the
first case it did not answer; one that stops answering hung there.  That case is answered
``Answer(error="crash: ...")`` or ``Answer(error="hang: ...")`` (a failed case), recorded
in ``incidents``, and the rest of the op goes to a fresh process; after
:data:`MAX_INCIDENTS` in one op its remaining cases are answered :data:`NOT_RUN` (failed,
never passed).  What is not pinned to a case stays a :class:`VerifyError` naming the
program and the op: an answer that is not JSON, more lines than requests, a nonzero exit
status after the last answer.  Requests are written while answers are read (one thread,
non-blocking pipes), so no pipe can fill up and deadlock.

``prepare(docs)`` asks a one-process-per-op program once, in one process, which of the
ops it provides (the first case of each), so that only those are started again.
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
# crashes and hangs in one op after which its remaining cases are not sent
MAX_INCIDENTS = 3
NOT_RUN = f"not run: the implementation crashed or hung {MAX_INCIDENTS} times in this op"
GAVE_UP = f"not run: the implementation crashed or hung in {MAX_INCIDENTS} ops before answering any request"


def describe(kind: str, message: str) -> str:
    """'crashed (SIGSEGV, signal 11)', 'hung (no answer within 10 s)'."""
    verb = {"crash": "crashed", "hang": "hung"}.get(kind, kind)
    return f"{verb} ({message})"


def _signal_name(rc: int) -> str:
    try:
        return f"{signal.Signals(-rc).name}, signal {-rc}"
    except ValueError:
        return f"signal {-rc}"


class _Stopped(Exception):
    """The child crashed or hung after answering the lines ``answered``: ``kind`` is
    "crash" or "hang", ``message`` what happened (a signal, an exit status, the deadline)."""

    def __init__(self, kind: str, message: str, answered: list):
        super().__init__(f"{kind}: {message}")
        self.kind, self.message, self.answered = kind, message, answered


class ProcessImplementation:
    """``argv`` speaking the protocol.  ``per_op``: one process per op (the documented
    behaviour for ``--cmd`` programs, which may read all of their input first) or one
    process for the whole run (verify's own workers).  ``extra``: fields added to every
    request (e.g. {"claim": ...}).

    ``incidents``: every crash or hang, as (op, case id, "crash" | "hang", message);
    ``not_run``: (op, number of cases) of every op given up after MAX_INCIDENTS."""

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
        self.incidents: list[tuple[str, str, str, str]] = []
        self.not_run: list[tuple[str, int]] = []
        # set (to the last incident, "op, case 'id': crashed (...)") when the child crashed
        # or hung in MAX_INCIDENTS ops before it ever answered a request (a program that
        # cannot start): it is not started again, every later case is answered GAVE_UP
        self.gave_up: str | None = None
        self._answered_any = False
        self._silent_ops: set = set()  # ops it crashed or hung in before any answer
        self._provides: dict[str, bool] = {}  # what prepare() learnt: op -> provided
        self._proc = None
        self._stderr = None
        self._headers_sent: set = set()
        if not per_op:
            self._start()  # a whole-run child starts now: its imports overlap verify's loading

    def with_extra(self, **fields):
        """The same program (and process) with more fields in every request; its incidents
        are recorded with this one's."""
        view = ProcessImplementation.__new__(ProcessImplementation)
        view.__dict__ = self.__dict__.copy()
        view.extra = {**self.extra, **fields}
        view._provides = {}  # other requests: what the probe learnt does not apply
        view._owner = self
        return view

    # ------------------------------------------------------------------ process
    def _owner_of(self):
        return getattr(self, "_owner", self)

    def _start(self):
        owner = self._owner_of()
        self._close_stderr()  # the previous process's, read by now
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

    def _death(self, answered, total) -> str:
        """What happened to a child that closed its output before answering everything
        (it is gone afterwards)."""
        p = self._owner_of()._proc
        try:
            rc = p.wait(timeout=self.timeout)
        except subprocess.TimeoutExpired:
            self._kill()
            rc = None
        tail = self._stderr_tail()
        if rc is None:
            what = "closed its output without exiting"
        elif rc < 0:
            what = _signal_name(rc)
        elif rc:
            what = f"exit status {rc}"
        else:
            what = f"exit status 0 after answering {answered} of {total} requests"
        self._drop()
        return what + (f": {tail}" if tail else "")

    def _drop(self):
        """Forget the (killed or exited) child: the next request starts a fresh one."""
        owner = self._owner_of()
        if owner._proc is not None:
            self._release(owner._proc)
        owner._proc = None

    def _exchange(self, op, ids, payload: bytes, close_after_writing: bool) -> list:
        """Write payload, read one answer line per id, with a deadline per case; a child
        that dies or misses a deadline raises :class:`_Stopped` with the lines answered."""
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
                    self._drop()
                    raise _Stopped("hang", f"no answer within {self.timeout:g} s", answers)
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
                        raise _Stopped("crash", self._death(len(answers), len(ids)), answers)
                    buf += chunk
                    *lines, buf = buf.split(b"\n")
                    if lines:
                        answers += [ln.decode(errors="replace") for ln in lines]
                        self._owner_of()._answered_any = True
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
    def _request(self, op, doc, case, jacobians) -> str:
        """One request line (their inputs as the vector file writes them: JSON-ready); the
        first of an op in a process carries the op's header."""
        owner = self._owner_of()
        req = {"op": op, "case": case["id"], "inputs": case["inputs"], "jacobians": jacobians, **self.extra}
        if op not in owner._headers_sent:
            req["header"] = {k: doc[k] for k in HEADER_KEYS if k in doc}
            owner._headers_sent.add(op)
        return json.dumps(req, separators=(",", ":"))

    def _ask(self, op, doc, cases, jacobians):
        """(answer lines, None) for ``cases``, or (the lines answered, _Stopped) when the
        child crashed or hung before answering them all (it is gone then)."""
        owner = self._owner_of()
        if owner._proc is None or owner._proc.poll() is not None:
            self._start()
        payload = self._payload([self._request(op, doc, c, jacobians) for c in cases])
        try:
            raw = self._exchange(op, [c["id"] for c in cases], payload, close_after_writing=self.per_op)
        except _Stopped as stop:
            return stop.answered, stop
        if self.per_op:
            self._finish(op)
        return raw, None

    def run(self, doc, inputs, jacobians=True):
        op = doc["op"]
        cases = doc["cases"]
        if not cases:
            return []
        if self.per_op and self._provides.get(op) is False:
            return None  # the probe's answer (prepare): not started again
        owner = self._owner_of()
        answers: list = []  # an Answer per case answered, None for not_provided
        incidents = 0
        while len(answers) < len(cases):
            if owner.gave_up:
                answers += [Answer(error=GAVE_UP) for _ in cases[len(answers) :]]
                break
            if incidents == MAX_INCIDENTS:
                owner.not_run.append((op, len(cases) - len(answers)))
                answers += [Answer(error=NOT_RUN) for _ in cases[len(answers) :]]
                break
            rest = cases[len(answers) :]
            if not self.per_op and not answers:
                rest = rest[:1]  # verify's own workers provide an op for every case or for none: ask one first
            raw, stop = self._ask(op, doc, rest, jacobians)
            answers += [self._parsed(op, c["id"], line) for c, line in zip(rest, raw)]
            if stop is not None:
                incidents += 1
                cid = cases[len(answers)]["id"]
                owner.incidents.append((op, cid, stop.kind, stop.message))
                answers.append(Answer(error=f"{stop.kind}: {stop.message}"))
                self._silent(op, cid, stop)
            elif not self.per_op and answers == [None]:
                return None
        if incidents == 0 and all(a is None for a in answers):
            return None
        return [Answer(error="not provided for this case") if a is None else a for a in answers]

    def _silent(self, op, cid, stop):
        """Count a crash or hang before the child ever answered; give up on it after
        MAX_INCIDENTS ops (a program that cannot start fails the same way in every op)."""
        owner = self._owner_of()
        if owner._answered_any:
            return
        owner._silent_ops.add(op)
        if len(owner._silent_ops) >= MAX_INCIDENTS:
            owner.gave_up = f"{op}, case {cid!r}: {describe(stop.kind, stop.message)}"

    @staticmethod
    def _payload(lines) -> bytes:
        return ("\n".join(lines) + "\n").encode() if lines else b""

    def _parsed(self, op, cid, line) -> Answer | None:
        """The Answer of one line; None for not_provided."""
        where = f"{self.name}: {op}, case {cid!r}"
        try:
            r = json.loads(line)
        except json.JSONDecodeError as exc:
            raise VerifyError(f"{where}: response is not JSON ({exc.msg}): {line[:60]!r}") from None
        if not isinstance(r, dict):
            raise VerifyError(f"{where}: response is not a JSON object: {line[:60]!r}")
        if r.get("not_provided"):
            return None
        if "error" in r:
            return Answer(error=str(r["error"]))
        if "outputs" in r:
            return Answer(r["outputs"], r.get("jacobians") or {})
        raise VerifyError(f"{where}: response has none of outputs, error, not_provided: {line[:60]!r}")

    # ------------------------------------------------------------------ probing
    def prepare(self, docs, jacobians=True):
        """Before the ops of a one-process-per-op program: start it once, send the first
        case of each of ``docs`` (documents of the cases that will be asked, each request
        with its op's header), and remember which ops answer not_provided: those are not
        started again.  The answers are not judged (each provided op's own process answers
        every case).  A probe process that crashes or hangs leaves that op undecided and
        the rest goes to a fresh one (MAX_INCIDENTS times); one that answers something
        that is not a JSON object, too many lines or exits nonzero decides nothing; a probe
        that finds no op provided is not trusted (a program may serve only the op of its
        first request).  Undecided ops are asked in their own process, as without it."""
        if not self.per_op:
            return
        firsts = [(d, d["cases"][0]) for d in docs if d["cases"]]
        if len(firsts) < 2:
            return  # one op: its own process is the probe
        decided: dict[str, bool] = {}
        incidents = 0
        rest = firsts
        while rest and incidents < MAX_INCIDENTS:
            self._start()
            lines = [self._request(d["op"], d, c, jacobians) for d, c in rest]
            ids = [f"{d['op']}: {c['id']}" for d, c in rest]
            stop = None
            try:
                raw = self._exchange("probing which ops it provides", ids, self._payload(lines), True)
            except _Stopped as s:
                raw, stop = s.answered, s
            except VerifyError:  # more lines than requests: nothing it said is trusted
                self.abort()
                break
            these = self._probe_answers(rest, raw)
            if these is None:  # not JSON objects: nothing it said is trusted
                self.abort()
                break
            if stop is None:
                try:
                    self._finish("probing which ops it provides")
                except VerifyError:  # more lines, a nonzero exit: nothing it said is trusted
                    self.abort()
                    break
                decided.update(these)
                break
            decided.update(these)
            incidents += 1
            d, c = rest[len(raw)]
            self._silent(d["op"], c["id"], stop)
            if self._owner_of().gave_up:
                break
            rest = rest[len(raw) + 1 :]  # the op it stopped at stays undecided
        if decided and not any(decided.values()):
            decided = {}
        self._provides = decided

    @staticmethod
    def _probe_answers(asked, raw) -> dict | None:
        """{op: provided} of the probe's answer lines; None if one is not a JSON object."""
        these = {}
        for (d, _), line in zip(asked, raw):
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                return None
            if not isinstance(r, dict):
                return None
            these[d["op"]] = not r.get("not_provided")
        return these

    # ---------------------------------------------------------------- the end
    def _close_stderr(self):
        owner = self._owner_of()
        if owner._stderr is not None:
            owner._stderr.close()
            owner._stderr = None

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
            self._close_stderr()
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
        tail = self._stderr_tail() if rc else ""
        self._close_stderr()
        if rc:
            what = f"crashed ({_signal_name(rc)})" if rc < 0 else f"exited with status {rc}"
            raise VerifyError(f"{self.name}: {what} at the end of the run" + (f" ({tail})" if tail else ""))

    def abort(self):
        """Stop the child without judging its exit (after another error)."""
        self._kill()
        self._drop()
        self._close_stderr()
