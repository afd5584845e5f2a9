"""What verify finds in the shipped adapters' libraries (docs/verify-findings.md): the
genuine defects stay flagged, the false verdicts of each class named in the issue do not
come back, and every DEFECT has its explanation in the adapter (its source or its
documentation), so the findings document never says "no explanation"."""

import pytest

from conformance.verify.report import markdown_findings, run_all

OPS = [
    "exp", "log", "slerp", "slerp_shortest", "distance_euclidean", "distance_intrinsic", "inverse",
    "to_matrix", "from_matrix", "from_axis_angle", "to_axis_angle", "to_rotvec",
]  # fmt: skip


@pytest.fixture(scope="module")
def ran():
    return run_all(OPS)


@pytest.fixture(scope="module")
def verdicts(ran):
    _, runs, missing = ran
    assert not missing, missing  # every shipped library is installed by `make setup`
    return {key: {r.op: r for r in results} for key, _impl, results, _ in runs}


def status(r):
    return "not provided" if not r.provided else ("DEFECT" if r.defect() is not None else r.status)


GENUINE = [  # the defects of the list, each checked by hand at high precision
    ("rowan", "log"),
    ("rowan", "exp"),
    ("numpy-quaternion", "log"),
    ("pyquaternion", "log"),
    ("transforms3d", "log"),
    ("transforms3d", "exp"),
    ("pytransform3d", "slerp"),
]


@pytest.mark.parametrize("library, op", GENUINE, ids=[f"{a}-{b}" for a, b in GENUINE])
def test_genuine_defects_stay_flagged(verdicts, library, op):
    assert status(verdicts[library][op]) == "DEFECT"


def test_pytransform3d_slerp_of_q_and_minus_q_is_the_defect_named(verdicts):
    f = verdicts["pytransform3d"]["slerp"].defect()
    assert f.case == "q,-q;t=0.5" and f.judged_by == "unit norm" and f.got == [0.0, 0.0, 0.0, 0.0]


FALSE = [  # (library, op, why it was called a DEFECT before)
    *[(lib, "from_matrix", "w = 0 tie / either sign") for lib in ("rowan", "numpy-quaternion", "pyquaternion", "transforms3d", "pytransform3d", "jaxlie")],
    *[(lib, "distance_euclidean", "inputs unit only to rounding") for lib in ("rowan", "numpy-quaternion", "pyquaternion")],
    *[(lib, "distance_intrinsic", "cancellation at 1e-15 apart") for lib in ("scipy", "numpy-quaternion", "eigen")],
    ("scipy", "to_axis_angle", "the adapter's norm underflowed"),
    ("pytransform3d", "from_axis_angle", "angle = pi normalised to -axis"),
    ("jaxlie", "inverse", "tangent Jacobians compared as ambient"),
    ("jaxlie", "to_matrix", "tangent Jacobians compared as ambient"),
    ("eigen", "slerp_shortest", "t outside [0, 1]"),
]  # fmt: skip


@pytest.mark.parametrize("library, op, why", FALSE, ids=[f"{a}-{b}" for a, b, _ in FALSE])
def test_former_false_defects_are_not_defects(verdicts, library, op, why):
    assert status(verdicts[library][op]) != "DEFECT", why


def test_an_angle_in_minus_pi_pi_is_the_same_rotation(verdicts):
    """pyquaternion's angle is in (-pi, pi] (its docstring): the random rotations it gives
    as (-axis, -angle) pass; what stays a DEFECT is its zero axis at 1e-300 (genuine)."""
    r = verdicts["pyquaternion"]["to_axis_angle"]
    assert not [v.case for v in r.failures if "random" in v.tags]
    assert "1e-300" in r.defect().case


def test_shortest_path_slerps_are_not_mapped_to_literal_slerp(verdicts):
    assert not verdicts["eigen"]["slerp"].provided and not verdicts["numpy-quaternion"]["slerp"].provided


def test_every_defect_is_explained(ran):
    text = markdown_findings(ran)
    assert "DEFECT" in text and "(no explanation recorded" not in text
