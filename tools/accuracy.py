"""`python -m tools.accuracy`: error in eps against rotation angle, quatspec and other libraries.

  python -m tools.accuracy           write docs/accuracy.json
  python -m tools.accuracy --plot    ... and docs/accuracy.png (needs matplotlib, which
                                     `make accuracy-plot` installs on the fly)

A conformance run restricted to the cases of a few ops whose inputs are one rotation: for
each case its rotation angle (exact, from the vector's double inputs) and, per library, the
normwise error of the values in eps against the spec at 60 digits (conformance.compare),
"fail" where the library refused the case or got the non-finite pattern wrong.  quatspec
runs its compiled kernels; the others through the verify adapters (rowan, scipy,
numpy-quaternion, Eigen), each on the ops it provides.  The PNG's "Source" text chunk holds
the SHA-256 of the JSON it was drawn from (tests/test_accuracy_plot.py checks both are current).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
from pathlib import Path

import mpmath

from conformance.implementation import Answer

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "docs" / "accuracy.json"
PLOT = ROOT / "docs" / "accuracy.png"
# ops whose inputs are one rotation (a unit quaternion, a rotation vector, an axis and angle)
OPS = ("log", "to_rotvec", "from_rotvec", "to_axis_angle", "from_axis_angle")
LIBRARIES = ("rowan", "scipy", "numpy-quaternion", "eigen")
# not one rotation, or (range-defect) a case whose expected value is what the spec's printed
# program gives in double range rather than the exact value (conformance/vectors.py)
SKIP_TAGS = {"bad-input", "nan-inf", "non-unit", "zero", "huge", "range-defect"}
FAIL = "fail"


def rotation_angle(inputs):
    """The rotation angle of a case's input at 60 digits, or None if it is not one rotation."""
    from conformance.vectors import decode

    with mpmath.workdps(60):
        if "q" in inputs:
            w, *v = [mpmath.mpf(decode(x)) for x in inputs["q"]]
            if abs(mpmath.sqrt(w * w + sum(x * x for x in v)) - 1) > mpmath.mpf(10) ** -6:
                return None
            return 2 * mpmath.atan2(mpmath.sqrt(sum(x * x for x in v)), abs(w))
        if "r" in inputs:
            return mpmath.sqrt(sum(mpmath.mpf(decode(x)) ** 2 for x in inputs["r"]))
        if "axis" in inputs:
            axis = [mpmath.mpf(decode(x)) for x in inputs["axis"]]
            if abs(mpmath.sqrt(sum(x * x for x in axis)) - 1) > mpmath.mpf(10) ** -12:
                return None
            return abs(mpmath.mpf(decode(inputs["angle"])))
    return None


def selected_cases(doc):
    """The op's cases that are one rotation with an angle in (0, pi], sorted by angle."""
    chosen = []
    for case in doc["cases"]:
        if SKIP_TAGS & set(case["tags"]):
            continue
        angle = rotation_angle(case["inputs"])
        if angle is None or not 0 < angle <= mpmath.pi:
            continue
        chosen.append((angle, case))
    chosen.sort(key=lambda x: (x[0], x[1]["id"]))
    return chosen


def _pi_minus(angles):
    with mpmath.workdps(60):  # pi - angle cancels: at double precision it would be noise
        return [float(f"{float(mpmath.pi - a):.17g}") for a in angles]


def quatspec_results(doc, cases, jacobians=False):
    """quatspec's compiled kernels on the cases (Implementation.run's result format)."""
    import numpy as np

    import quatspec
    import quatspec._native

    if quatspec._native.library() is None:
        raise SystemExit("tools.accuracy: the C library is not loaded (run `make build`)")
    fn = getattr(quatspec, doc["op"])
    results = []
    for c in cases:
        args = [np.asarray(c[a["name"]], dtype=np.float64) for a in doc["inputs"]]
        got = fn(*args)
        got = got if isinstance(got, tuple) else (got,)
        outs = {o["name"]: np.asarray(g).reshape(-1).tolist() for o, g in zip(doc["outputs"], got)}
        results.append(Answer(outputs=outs))
    return results


def errors(doc, chosen, run):
    """Per chosen case, the error in eps (3 significant digits) or FAIL; None if not provided."""
    from conformance.judge import error_eps
    from conformance.vector_io import decode, decoded_inputs

    sub = dict(doc, cases=[c for _, c in chosen])
    results = run(sub, [decoded_inputs(c) for _, c in chosen], False)
    if results is None:
        return None
    out = []
    for (_, case), res in zip(chosen, results):
        if res.error is not None or res.outputs is None:
            out.append(FAIL)
            continue
        got = [float(x) for o in doc["outputs"] for x in res.outputs[o["name"]]]
        exp = [decode(x) for o in doc["outputs"] for x in case["expected"][o["name"]]]
        e = error_eps(got, exp, decode(case["scales"]["value"]))
        out.append(FAIL if not math.isfinite(e) else float(f"{e:.3g}"))
    return out


def collect(log=print) -> dict:
    from conformance.libraries import adapter
    from conformance.vector_io import load

    impls = {}
    for name in LIBRARIES:  # each isolated in its own process, as verify runs them
        a = adapter(name)
        impls[name] = a.implementation(name, 60) if isinstance(a, type) else a(60)  # type: ignore[attr-defined]  # a PythonLibrary subclass
    ops: dict = {}
    data = {
        "about": "GENERATED by `make accuracy-plot` (python -m tools.accuracy); do not edit.",
        "method": "error of the values in eps (normwise, conformance/judge.py) against the spec at 60 digits",
        "libraries": {"quatspec": "quatspec (compiled C kernels)"} | {n: i.name for n, i in impls.items()},
        "ops": ops,
    }
    for op in OPS:
        doc = load(op)
        chosen = selected_cases(doc)
        errs = {"quatspec": errors(doc, chosen, quatspec_results)}
        for name, impl in impls.items():
            e = errors(doc, chosen, impl.run)
            if e is not None:
                errs[name] = e
        ops[op] = {
            "tolerance_eps": doc["tolerance_eps"],
            "cases": [c["id"] for _, c in chosen],
            "angle": [float(f"{float(a):.17g}") for a, _ in chosen],
            "pi_minus_angle": _pi_minus([a for a, _ in chosen]),
            "errors": errs,
        }
        log(f"  accuracy: {op:16s} {len(chosen)} cases, {', '.join(errs)}")
    for impl in impls.values():
        impl.close()
    return data


def dumps(data) -> str:
    return json.dumps(data, indent=1, sort_keys=False) + "\n"


def digest(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


STYLE = {  # library -> (marker, colour, size); quatspec filled, drawn on top
    "quatspec": ("o", "black", 10),
    "rowan": ("v", "tab:red", 22),
    "scipy": ("s", "tab:blue", 18),
    "numpy-quaternion": ("^", "tab:green", 22),
    "eigen": ("D", "tab:purple", 16),
}
FLOOR, CEIL = 1e-2, 1e17  # where exact results and failures are drawn
KNEE = 1e-17  # below it the angle axis is compressed 50 times: the cases sit at 1e-300 and 5e-324


def _squeeze(x):
    import numpy as np

    lx = np.log10(np.maximum(x, 5e-324))  # the smallest double: scale limits may start at 0
    k = math.log10(KNEE)
    return np.where(lx >= k, lx, k + (lx - k) / 50)


def _unsqueeze(y):
    import numpy as np

    k = math.log10(KNEE)
    return 10.0 ** np.where(y >= k, y, k + (y - k) * 50)


def plot(data, text, path=PLOT):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter, NullLocator

    ops = list(data["ops"])
    fig, axes = plt.subplots(len(ops), 2, figsize=(11, 2.3 * len(ops)), sharey=True, squeeze=False)
    for row, op in zip(axes, ops):
        entry = data["ops"][op]
        for z, (lib, errs) in enumerate(reversed(list(entry["errors"].items()))):  # quatspec on top
            marker, colour, size = STYLE.get(lib, ("x", "grey", 20))
            ys = [CEIL if e == FAIL else max(e, FLOOR) for e in errs]
            for ax, xs, keep in (
                (row[0], entry["angle"], [True] * len(ys)),
                (row[1], entry["pi_minus_angle"], [a > math.pi / 2 for a in entry["angle"]]),
            ):
                pts = [(x, y) for x, y, k in zip(xs, ys, keep) if k and x > 0]
                if pts:
                    face = colour if lib == "quatspec" else "none"
                    ax.scatter(
                        *zip(*pts), marker=marker, s=size, facecolors=face, edgecolors=colour, label=lib, zorder=3 + z
                    )
        row[0].set_xscale("function", functions=(_squeeze, _unsqueeze))
        row[0].set_xticks([1e-300, 1e-100, 1e-16, 1e-12, 1e-8, 1e-4, 1])
        row[0].xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"$10^{{{round(math.log10(x))}}}$"))
        row[0].xaxis.set_minor_locator(NullLocator())
        row[1].set_xscale("log")
        for ax in row:
            ax.set_yscale("log")
            ax.set_ylim(FLOOR / 3, CEIL * 10)
            ax.axhline(entry["tolerance_eps"], color="grey", ls="--", lw=0.8)
            ax.grid(True, which="major", lw=0.3)
        row[0].set_ylabel(f"{op}\nerror (eps)")
        row[0].set_xlim(3e-324, 10)
        row[1].set_xlim(1e-17, 2)
    axes[-1][0].set_xlabel(f"rotation angle (rad); below {KNEE:g} the axis is compressed")
    axes[-1][1].set_xlabel("pi - rotation angle (rad), angles above pi/2")
    axes[0][0].set_title(
        f"exact drawn at {FLOOR:g}, failures at {CEIL:g}; dashed: quatspec's tolerance;"
        " cases tagged range-defect left out",
        fontsize=8,
        loc="left",
    )
    found = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels()):
            found.setdefault(label, h)
    handles = {k: found[k] for k in sorted(found, key=lambda k: list(STYLE).index(k) if k in STYLE else 99)}
    names = data["libraries"]
    fig.legend(
        list(handles.values()),
        [names.get(k, k) for k in handles],
        loc="lower center",
        ncol=3,
        fontsize=8,
        frameon=False,
    )
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    meta = {"Title": "quatspec accuracy against rotation angle", "Source": f"docs/accuracy.json sha256={digest(text)}"}
    fig.savefig(path, dpi=90, metadata=meta)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.accuracy", description=__doc__)
    ap.add_argument("--plot", action="store_true", help="also draw docs/accuracy.png (needs matplotlib)")
    ap.add_argument("--replot", action="store_true", help="only redraw the PNG from docs/accuracy.json")
    args = ap.parse_args(argv)
    if args.replot:
        text = DATA.read_text()
        plot(json.loads(text), text)
        print(f"wrote {PLOT.relative_to(ROOT)}")
        return 0
    data = collect()
    text = dumps(data)
    DATA.write_text(text)
    print(f"wrote {DATA.relative_to(ROOT)}")
    if args.plot:
        plot(data, text)
        print(f"wrote {PLOT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
