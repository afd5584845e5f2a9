/* SPDX-License-Identifier: MIT
 * A program that uses an installed quatspec: tests/test_packaging.py builds it against an
 * install prefix (make install, cmake --install) with CMake and with pkg-config, then runs it.
 * Exit status 0 when every result is the rotation it must be.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include <quatspec.h>
#include <quatspec_batch.h>

static int near(double a, double b) { return fabs(a - b) <= 1e-15; }

int main(void)
{
    const double h = 0.70710678118654752440; /* cos(pi/4) = sin(pi/4) */
    const double rz90[4] = {h, 0.0, 0.0, h}, rx90[4] = {h, h, 0.0, 0.0}, y[3] = {0.0, 1.0, 0.0};
    double q[4], v[3], logq[4], d_q[16], pairs[8], products[8];
    int ok, i;

    /* multiply(q, p) applies p first: Rx90 takes y to z, then Rz90 leaves z where it is */
    qs_multiply(rz90, rx90, q);
    qs_rotate(q, y, v);
    ok = near(v[0], 0.0) && near(v[1], 0.0) && near(v[2], 1.0);
    printf("rotate: %.17g %.17g %.17g\n", v[0], v[1], v[2]);

    /* log of a 90-degree rotation about z: (0, 0, 0, pi/4); a NULL Jacobian is skipped */
    qs_log_with_jacobians(rz90, logq, NULL);
    qs_log_with_jacobians(rz90, logq, d_q);
    ok = ok && near(logq[0], 0.0) && near(logq[3], 0.78539816339744830962) && isfinite(d_q[0]);
    printf("log: %.17g %.17g %.17g %.17g\n", logq[0], logq[1], logq[2], logq[3]);

    /* the batch kernels: two products at once, each the same as qs_multiply */
    for (i = 0; i < 4; ++i) {
        pairs[i] = rz90[i];
        pairs[4 + i] = rx90[i];
    }
    qs_multiply_batch(2, pairs, pairs, products);
    ok = ok && near(products[0], 0.0) && near(products[3], 1.0) && near(products[4], 0.0) && near(products[5], 1.0);
    printf("batch: %.17g %.17g\n", products[3], products[5]);

    printf("%s\n", ok ? "consumer: ok" : "consumer: WRONG RESULT");
    return ok ? 0 : 1;
}
