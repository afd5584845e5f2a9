/* SPDX-License-Identifier: MIT */
/* Test support for tests/test_equality_*.py (hand-written, not generated): every spec entry
 * of the generated C called row by row through its dispatch table
 * (generated/c/quatspec_dispatch.h) with any choice of requested Jacobians, so that one
 * ctypes call covers a whole batch.  The batch kernels (quatspec_batch.h) always request
 * every Jacobian; a C user may pass NULL for any of them, and this driver does.
 *
 * Two builds:
 *   plain   cc rows_driver.c quatspec.c quatspec_dispatch.c: the library's code as it is.
 *   traced  cc -DQS_ROWS_TRACE_LIBM rows_driver.c quatspec_dispatch.c: quatspec.c is
 *           included here with every libm function that is not correctly rounded by IEEE
 *           754 (all but sqrt and fabs) wrapped in a counter, so each row reports which of
 *           them its call evaluated: the path the C actually took, on that input (with
 *           QUATSPEC_NO_SINCOS: a sincos is its sin and its cos, counted).
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "quatspec_dispatch.h"

#ifdef QS_ROWS_TRACE_LIBM
/* the order of qs_rows_traced()'s names */
#define QS_ROWS_N_TRACED 12
static unsigned long qs_rows_calls[QS_ROWS_N_TRACED];
/* a function, not a comma expression: nested calls (hypot(hypot(a, b), c)) then count
 * in sequence */
static double qs_rows_counted(int k, double value)
{
    qs_rows_calls[k]++;
    return value;
}
#define QS_ROWS_COUNT(k, call) qs_rows_counted(k, call)
#define sin(x) QS_ROWS_COUNT(0, sin(x))
#define cos(x) QS_ROWS_COUNT(1, cos(x))
#define tan(x) QS_ROWS_COUNT(2, tan(x))
#define exp(x) QS_ROWS_COUNT(3, exp(x))
#define log(x) QS_ROWS_COUNT(4, log(x))
#define log1p(x) QS_ROWS_COUNT(5, log1p(x))
#define atan(x) QS_ROWS_COUNT(6, atan(x))
#define atan2(y, x) QS_ROWS_COUNT(7, atan2(y, x))
#define asin(x) QS_ROWS_COUNT(8, asin(x))
#define acos(x) QS_ROWS_COUNT(9, acos(x))
#define hypot(x, y) QS_ROWS_COUNT(10, hypot(x, y))
#define pow(x, y) QS_ROWS_COUNT(11, pow(x, y))
/* sin and cos as two counted calls where the library makes one sincos (the same bits:
 * tests/test_c_sincos.py) */
#define QUATSPEC_NO_SINCOS 1
#include "quatspec.c"

const char *qs_rows_traced(void)
{
    return "sin,cos,tan,exp,log,log1p,atan,atan2,asin,acos,hypot,pow";
}
#else
#define QS_ROWS_N_TRACED 0

const char *qs_rows_traced(void)
{
    return "";
}
#endif

/* Run entry `name` over n rows.  in[i] holds n rows of input i (input_sizes[i] doubles per
 * row, 1 for a scalar), out[j] n rows of output j, jac[i] n rows of d_<input i>
 * (out_size * input_sizes[i] doubles per row).  mode < 0 calls the value function; mode >= 0
 * calls with_jacobians, requesting d_<input i> iff bit i of mode is set (NULL otherwise).
 * In the traced build, calls (if not NULL) receives per row the number of calls of each
 * function qs_rows_traced() names.  alias_in >= 0: output alias_out (of input alias_in's
 * size) is the input's array, as quatspec.h allows: each row's input is copied into the
 * output row, which is then passed as both.  Returns 0, or -1 if there is no such entry. */
int qs_rows_run(const char *name, int mode, size_t n, const double *const *in, double *const *out,
                double *const *jac, unsigned long *calls, int alias_in, int alias_out)
{
    const qs_dispatch_entry *e = qs_dispatch_find(name);
    const double *row_in[QS_DISPATCH_MAX_ARGS];
    double *row_out[QS_DISPATCH_MAX_ARGS];
    double *row_jac[QS_DISPATCH_MAX_ARGS];
    size_t r;
    int i;
    if (e == NULL) {
        return -1;
    }
    for (r = 0; r < n; ++r) {
        for (i = 0; i < e->n_inputs; ++i) {
            size_t k = e->input_sizes[i] ? (size_t)e->input_sizes[i] : 1u;
            row_in[i] = in[i] + k * r;
            row_jac[i] = (mode >= 0 && ((mode >> i) & 1)) ? jac[i] + (size_t)e->out_size * k * r : NULL;
        }
        for (i = 0; i < e->n_outputs; ++i) {
            size_t k = e->output_sizes[i] ? (size_t)e->output_sizes[i] : 1u;
            row_out[i] = out[i] + k * r;
        }
        if (alias_in >= 0) {
            memcpy(row_out[alias_out], row_in[alias_in], (size_t)e->output_sizes[alias_out] * sizeof(double));
            row_in[alias_in] = row_out[alias_out];
        }
#ifdef QS_ROWS_TRACE_LIBM
        for (i = 0; i < QS_ROWS_N_TRACED; ++i) {
            qs_rows_calls[i] = 0;
        }
#endif
        if (mode < 0) {
            e->value(row_in, row_out);
        } else {
            e->with_jacobians(row_in, row_out, row_jac);
        }
#ifdef QS_ROWS_TRACE_LIBM
        if (calls != NULL) {
            for (i = 0; i < QS_ROWS_N_TRACED; ++i) {
                calls[(size_t)QS_ROWS_N_TRACED * r + (size_t)i] = qs_rows_calls[i];
            }
        }
#else
        (void)calls;
#endif
    }
    return 0;
}

/* out[i] = f(x[i]) (or f(x[i], y[i])) for the C library's function named `name`, over n
 * elements: the generated NumPy code run with these in place of NumPy's own (SIMD) versions
 * computes exactly what the C computes, if both print the same arithmetic.  Returns 0, or
 * -1 for an unknown name. */
int qs_rows_libm(const char *name, size_t n, const double *x, const double *y, double *out)
{
    size_t i;
    double (*f1)(double) = NULL;
    double (*f2)(double, double) = NULL;
    if (strcmp(name, "sin") == 0) {
        f1 = sin;
    } else if (strcmp(name, "cos") == 0) {
        f1 = cos;
    } else if (strcmp(name, "tan") == 0) {
        f1 = tan;
    } else if (strcmp(name, "exp") == 0) {
        f1 = exp;
    } else if (strcmp(name, "log") == 0) {
        f1 = log;
    } else if (strcmp(name, "log1p") == 0) {
        f1 = log1p;
    } else if (strcmp(name, "atan") == 0) {
        f1 = atan;
    } else if (strcmp(name, "asin") == 0) {
        f1 = asin;
    } else if (strcmp(name, "acos") == 0) {
        f1 = acos;
    } else if (strcmp(name, "atan2") == 0) {
        f2 = atan2;
    } else if (strcmp(name, "hypot") == 0) {
        f2 = hypot;
    } else if (strcmp(name, "pow") == 0) {
        f2 = pow;
    } else {
        return -1;
    }
    for (i = 0; i < n; ++i) {
        out[i] = f1 != NULL ? f1(x[i]) : f2(x[i], y[i]);
    }
    return 0;
}
