"""docs/casadi.md's optimal-control example, run as written: `local` as the terminal residual
of a slew solved by casadi.Opti + IPOPT, which must converge to the target attitude."""

import re

import numpy as np
import pytest
from conftest import ROOT


def test_the_ocp_with_local_as_terminal_residual_reaches_the_target():
    import quatspec as qs

    text = (ROOT / "docs" / "casadi.md").read_text()
    block = re.search(r"<!-- ocp-local -->\n```python\n(.*?)```", text, re.S)
    assert block, "docs/casadi.md lost its <!-- ocp-local --> example"
    ns: dict = {}
    exec(block.group(1), ns)  # noqa: S102 - the project's own documentation
    assert ns["sol"].stats()["success"]
    # the weighted terminal cost leaves a small error: far below the 2 rad slew
    assert ns["error"] < 1e-3
    # the final attitude, read back through the NumPy package, is the target's rotation
    q_end = np.asarray(ns["sol"].value(ns["q"]))[:, -1]
    assert np.linalg.norm(qs.local(q_end, ns["q_target"])) == pytest.approx(ns["error"], rel=1e-6, abs=1e-12)
    assert abs(np.linalg.norm(q_end) - 1) < 1e-9  # the exponential-map step keeps |q|
