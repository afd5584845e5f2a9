"""The seed document's formulas written out by hand, for tests that compare the spec with
them in high precision (mpmath numbers in, mpmath numbers out)."""


def qmul(q, p):  # seed eq. 14: the Hamilton product q (x) p, scalar first
    qw, qx, qy, qz = q
    pw, px, py, pz = p
    return [
        qw * pw - qx * px - qy * py - qz * pz,
        qx * pw + qw * px - qz * py + qy * pz,
        qy * pw + qz * px + qw * py - qx * pz,
        qz * pw - qy * px + qx * py + qw * pz,
    ]
