"""Conventions a library's documentation states, checked as claims against its code.

An adapter declares a :class:`Claim`: a library function, what the claim is about (e.g.
the frame of an angular velocity), the reading its documentation gives, and which
quatspec op each possible reading means.  verify runs the function against the ordinary
cases of every reading's op: the reading whose op passes is what the code computes.  The
report then says whether code and documentation agree (rowan's calculus.derivative: the
docstring says qdot = 1/2 v q, world frame; the code computes 1/2 q v, body frame).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from . import runner
from .vector_io import load


@dataclass(frozen=True)
class Claim:
    function: str  # the library function, as its documentation names it
    about: str  # what the claim is about ("frame of the angular velocity")
    documented: str  # the reading the documentation states ("world")
    source: str  # where it says so (a short quote)
    readings: dict = field(default_factory=dict)  # reading -> quatspec op of that reading


@dataclass
class ClaimResult:
    claim: Claim
    results: dict  # reading -> OpResult (ordinary cases)
    code: str | None  # the reading the code computes (its op passes), or None

    @property
    def agrees(self) -> bool | None:
        return None if self.code is None else self.code == self.claim.documented

    def sentence(self) -> str:
        c = self.claim
        counts = "; ".join(
            f"as {reading} ({c.readings[reading]}): {r.passed}/{r.total} ordinary cases pass"
            for reading, r in self.results.items()
        )
        head = f"{c.function} ({c.about}): the documentation says {c.documented} ({c.source})"
        if self.code is None:
            return f"{head}; the code matches no reading [{counts}]"
        if self.agrees:
            return f"{head}; the code computes {self.code} too: code and documentation agree [{counts}]"
        return f"{head}; the code computes {self.code}: CODE AND DOCUMENTATION DISAGREE [{counts}]"


def _share(r) -> float:
    judged = r.total - r.all.out_of_range
    return r.passed / judged if r.provided and judged else 0.0


def _reading(results) -> str | None:
    """The reading the code computes: the one whose op passes (nearly) every ordinary case
    (at least 90%: an accuracy failure is not a convention) while every other reading's
    op fails most of them (passes at most half); None when that is not clear."""
    shares = {reading: _share(r) for reading, r in results.items()}
    best = max(shares, key=lambda k: shares[k])
    others = [v for k, v in shares.items() if k != best]
    return best if shares[best] >= 0.9 and all(v <= 0.5 for v in others) else None


def _ordinary(case) -> bool:
    return "bad-input" not in case["tags"] and "non-unit" not in case["tags"] and "non-rotation" not in case["tags"]


def check(impl, claims, directory, progress=None) -> list:
    """Each claim's result: ``impl.with_extra(claim=...)`` runs the claimed function."""
    out = []
    for c in claims:
        results = {}
        for reading, op in c.readings.items():
            if progress:
                progress(f"claim {c.function} as {op}")
            view = impl.with_extra(claim=c.function)
            results[reading] = runner.check_doc(view, load(op, directory), with_jacobians=False, select=_ordinary)
        out.append(ClaimResult(c, results, _reading(results)))
    return out
