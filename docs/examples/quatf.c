/* quatf.c: a small float32 quaternion library, the walk-through of docs/verify.md.
 * Scalar first (w, x, y, z), as quatspec.  qsf_multiply has the composition-order bug of
 * FIELD-NOTES (cmath3d): it computes p (x) q instead of q (x) p. */

void qsf_conjugate(const float q[4], float out[4])
{
    out[0] = q[0];
    out[1] = -q[1];
    out[2] = -q[2];
    out[3] = -q[3];
}

void qsf_dot(const float q[4], const float p[4], float *out)
{
    *out = q[0] * p[0] + q[1] * p[1] + q[2] * p[2] + q[3] * p[3];
}

void qsf_multiply(const float q[4], const float p[4], float out[4])
{
    const float *a = p, *b = q; /* the bug: the factors swapped */
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
}
