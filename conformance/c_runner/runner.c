/* qs_conformance: the standalone C conformance runner.
 *
 * Reads the line-oriented mirror of the vector set (build/vectors-text/<op>.txt, hex
 * floats, made from conformance/vectors/<op>.json by `make vectors-text`; format in
 * conformance/mirror.py) and checks every spec entry of the generated C library, through
 * the generated dispatch table (generated/c/quatspec_dispatch.c), with no Python involved.
 * For each case it calls qs_<op>_with_jacobians and qs_<op> (through the dispatch
 * wrappers, which take doubles) on exactly-sized heap buffers (so sanitizers and valgrind
 * see any out-of-bounds access) and judges them by the one rule of conformance/judge.py,
 * mirrored here line for line:
 *
 *   1. out of range (neither passed nor failed): a case tagged "out-of-range", or tagged
 *      "full-range" when the library covers only the ordinary range (--covers ordinary).
 *   2. error = max |got - expected| / max(scale, tiny) / eps, with eps = 2^-52 and tiny =
 *      2^-1022 (2^-23 and 2^-126 for a float library); a non-finite expected or got value
 *      must be matched exactly in class, else the error is infinite.
 *
 * The vector set must be for the library's precision (QS_DISPATCH_SCALAR_BITS of the
 * dispatch header: 64 reads build/vectors-text, 32 build/vectors-text/float32, whose
 * inputs are floats, so the double wrappers pass them on exactly); the file header says
 * which, and a mismatch is an error.
 *   3. a case passes when the value (of both functions) and every checked Jacobian are
 *      within the entry's tolerance.
 *
 *   qs_conformance [--dir DIR] [--op NAME]... [--max-cases N] [--covers full|ordinary] [--machine]
 *
 * Prints per operation: passed/judged and the worst error in eps (value/Jacobian), the
 * cases out of range and the first failing case.  Exit status: 0 all pass, 1 some case
 * fails, 2 bad usage or a malformed vector file (one line naming the file, line and case).
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "quatspec_dispatch.h"

#ifndef QS_DISPATCH_SCALAR_BITS
#error "quatspec_dispatch.h must define QS_DISPATCH_SCALAR_BITS (64 or 32): regenerate it"
#endif
#if QS_DISPATCH_SCALAR_BITS == 64
#define EPS 0x1p-52
#define TINY 0x1p-1022
#define PRECISION "float64"
#elif QS_DISPATCH_SCALAR_BITS == 32
#define EPS 0x1p-23
#define TINY 0x1p-126
#define PRECISION "float32"
#else
#error "QS_DISPATCH_SCALAR_BITS must be 64 or 32"
#endif
#define MAX_OPS 256
#define ID_MAX 256
#define MAX_TAGS 32
#define FULL_RANGE_TAG "full-range"
#define OUT_OF_RANGE_TAG "out-of-range"

typedef struct reader {
    const char *path;
    char *text;   /* whole file, NUL-terminated; lines are cut in place */
    char *next;   /* start of the next line */
    long lineno;
    char *line;   /* current line */
    char *cursor; /* parse position within the line */
    char case_id[ID_MAX];
} reader;

typedef struct op_result {
    long total, passed, out_of_range, judged, jac_not_checked;
    double tol;
    double worst_value, worst_jac; /* worst_jac < 0: no Jacobian compared */
    char first_fail[ID_MAX];
    char first_fail_what[96];
    double first_fail_err;
} op_result;

static void fail_file(const reader *r, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "qs_conformance: %s:%ld: ", r->path, r->lineno);
    if (r->case_id[0] != '\0') {
        fprintf(stderr, "case '%s': ", r->case_id);
    }
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    exit(2);
}

static void *xmalloc(size_t n)
{
    void *p = malloc(n == 0 ? 1 : n);
    if (p == NULL) {
        fprintf(stderr, "qs_conformance: out of memory\n");
        exit(2);
    }
    return p;
}

static int read_file(reader *r, const char *path)
{
    FILE *f = fopen(path, "rb");
    long n = 0;
    size_t got;
    memset(r, 0, sizeof *r);
    r->path = path;
    if (f == NULL) {
        return 0;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (n = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        fail_file(r, "cannot read (%s)", strerror(errno));
    }
    r->text = xmalloc((size_t)n + 1);
    got = fread(r->text, 1, (size_t)n, f);
    fclose(f);
    if (got != (size_t)n) {
        fail_file(r, "short read");
    }
    r->text[n] = '\0';
    r->next = r->text;
    return 1;
}

/* Advance to the next line; returns 0 at end of file. */
static int next_line(reader *r)
{
    char *nl;
    if (r->next == NULL || *r->next == '\0') {
        r->line = NULL;
        return 0;
    }
    r->line = r->next;
    nl = strchr(r->line, '\n');
    if (nl != NULL) {
        *nl = '\0';
        r->next = nl + 1;
    } else {
        r->next = r->line + strlen(r->line);
    }
    r->lineno++;
    r->cursor = r->line;
    return 1;
}

static void expect_line(reader *r, const char *what)
{
    if (!next_line(r)) {
        fail_file(r, "file ends where a '%s' line was expected", what);
    }
}

/* Next space-separated token of the current line, or NULL at its end. */
static char *token(reader *r)
{
    char *start, *end;
    while (*r->cursor == ' ') {
        r->cursor++;
    }
    if (*r->cursor == '\0') {
        return NULL;
    }
    start = r->cursor;
    end = strchr(start, ' ');
    if (end == NULL) {
        r->cursor = start + strlen(start);
    } else {
        *end = '\0';
        r->cursor = end + 1;
    }
    return start;
}

static void keyword(reader *r, const char *kw)
{
    char *t = token(r);
    if (t == NULL || strcmp(t, kw) != 0) {
        fail_file(r, "expected a '%s' line, got '%s'", kw, t == NULL ? "" : t);
    }
}

static double number(reader *r, const char *what)
{
    char *t = token(r), *end;
    double x;
    if (t == NULL) {
        fail_file(r, "%s: too few numbers on the line", what);
    }
    errno = 0;
    x = strtod(t, &end);
    if (end == t || *end != '\0') {
        fail_file(r, "%s: '%s' is not a number", what, t);
    }
    return x;
}

static long integer(reader *r, const char *what)
{
    char *t = token(r), *end;
    long x;
    if (t == NULL) {
        fail_file(r, "%s: missing", what);
    }
    x = strtol(t, &end, 10);
    if (end == t || *end != '\0' || x < 0) {
        fail_file(r, "%s: '%s' is not a count", what, t);
    }
    return x;
}

static void end_of_line(reader *r, const char *what)
{
    char *t = token(r);
    if (t != NULL) {
        fail_file(r, "%s: unexpected extra field '%s'", what, t);
    }
}

static void read_numbers(reader *r, double *dst, int n, const char *what)
{
    int i;
    for (i = 0; i < n; i++) {
        dst[i] = number(r, what);
    }
    end_of_line(r, what);
}

/* Header "inputs|outputs <n> <name> <size> ..." must match the dispatch entry. */
static void check_args(reader *r, const char *kw, int n, const char *const *names, const int *sizes)
{
    int i;
    char *t;
    expect_line(r, kw);
    keyword(r, kw);
    if (integer(r, kw) != n) {
        fail_file(r, "%s: the library's entry has %d", kw, n);
    }
    for (i = 0; i < n; i++) {
        t = token(r);
        if (t == NULL || strcmp(t, names[i]) != 0) {
            fail_file(r, "%s: argument %d is '%s', the library's entry has '%s'", kw, i, t == NULL ? "" : t, names[i]);
        }
        if (integer(r, kw) != sizes[i]) {
            fail_file(r, "%s: size of '%s' differs from the library's entry (%d)", kw, names[i], sizes[i]);
        }
    }
    end_of_line(r, kw);
}

static const char *fp_class(double x)
{
    if (isnan(x)) {
        return "nan";
    }
    if (isinf(x)) {
        return x > 0 ? "+inf" : "-inf";
    }
    return "finite";
}

/* Rule 2: the error of one block in eps, as conformance/judge.py error_eps. */
static double error_eps(const double *got, const double *expected, int n, double scale)
{
    double worst = 0.0, d, e;
    int i;
    if (!(scale >= TINY)) {
        scale = isnan(scale) ? TINY : (scale < TINY ? TINY : scale);
    }
    for (i = 0; i < n; i++) {
        const char *cg = fp_class(got[i]), *ce = fp_class(expected[i]);
        if (strcmp(cg, "finite") != 0 || strcmp(ce, "finite") != 0) {
            if (strcmp(cg, ce) != 0) {
                return HUGE_VAL;
            }
            continue;
        }
        d = fabs(got[i] - expected[i]);
        if (isinf(d)) { /* both finite but the difference overflows */
            e = fabs(got[i] / 2 - expected[i] / 2) / scale / EPS * 2;
        } else {
            e = d / scale / EPS;
        }
        if (e > worst) {
            worst = e;
        }
    }
    return worst;
}

static int width(int size) { return size == 0 ? 1 : size; }

static void note_failure(op_result *res, const char *id, const char *what, double err)
{
    if (res->first_fail[0] == '\0') {
        snprintf(res->first_fail, sizeof res->first_fail, "%s", id);
        snprintf(res->first_fail_what, sizeof res->first_fail_what, "%s", what);
        res->first_fail_err = err;
    }
}

/* Record err against the worst so far and the tolerance; 0 (and the first failure noted)
 * if it is out of tolerance.  !(err <= tol) so that a NaN error fails. */
static int judge(op_result *res, double *worst, const char *id, const char *what, double err, double tol)
{
    if (err > *worst) {
        *worst = err;
    }
    if (!(err <= tol)) {
        note_failure(res, id, what, err);
        return 0;
    }
    return 1;
}

/* The outputs of one call, concatenated in order into flat. */
static void flatten_outputs(const qs_dispatch_entry *e, double *const *outs, double *flat)
{
    int i, off = 0;
    for (i = 0; i < e->n_outputs; i++) {
        memcpy(flat + off, outs[i], sizeof(double) * (size_t)width(e->output_sizes[i]));
        off += width(e->output_sizes[i]);
    }
}

static void run_op(const qs_dispatch_entry *e, const char *dir, long max_cases, int ordinary_only, op_result *res)
{
    char path[4096];
    reader r;
    double tol, scale;
    long n_cases, c;
    int i, n_in_total = 0;
    double *in[QS_DISPATCH_MAX_ARGS], *out[QS_DISPATCH_MAX_ARGS], *out2[QS_DISPATCH_MAX_ARGS];
    double *jac[QS_DISPATCH_MAX_ARGS], *exp_jac[QS_DISPATCH_MAX_ARGS], jac_scale[QS_DISPATCH_MAX_ARGS];
    double *exp_out, *got_flat, *inbuf;
    int nojac;
    char *t;

    memset(res, 0, sizeof *res);
    res->worst_jac = -1.0;
    snprintf(path, sizeof path, "%s/%s.txt", dir, e->name);
    if (!read_file(&r, path)) {
        fprintf(stderr, "qs_conformance: %s: no vectors for operation '%s' (%s); run `make vectors-text`\n",
                path, e->name, strerror(errno));
        exit(2);
    }
    expect_line(&r, "format");
    if (strcmp(r.line, "quatspec-vectors-txt/2") != 0) {
        fail_file(&r, "not a quatspec-vectors-txt/2 file (first line '%.40s')", r.line);
    }
    expect_line(&r, "op");
    keyword(&r, "op");
    t = token(&r);
    if (t == NULL || strcmp(t, e->name) != 0) {
        fail_file(&r, "file is for operation '%s', expected '%s'", t == NULL ? "" : t, e->name);
    }
    expect_line(&r, "precision");
    keyword(&r, "precision");
    t = token(&r);
    if (t == NULL || strcmp(t, PRECISION) != 0) {
        fail_file(&r, "vectors for %s, the library computes in %s (QS_DISPATCH_SCALAR_BITS %d): use the %s set",
                  t == NULL ? "?" : t, PRECISION, QS_DISPATCH_SCALAR_BITS, PRECISION);
    }
    end_of_line(&r, "precision");
    expect_line(&r, "tolerance_eps");
    keyword(&r, "tolerance_eps");
    tol = number(&r, "tolerance_eps");
    end_of_line(&r, "tolerance_eps");
    res->tol = tol;
    check_args(&r, "inputs", e->n_inputs, e->input_names, e->input_sizes);
    check_args(&r, "outputs", e->n_outputs, e->output_names, e->output_sizes);
    expect_line(&r, "cases");
    keyword(&r, "cases");
    n_cases = integer(&r, "cases");
    end_of_line(&r, "cases");

    for (i = 0; i < e->n_inputs; i++) {
        n_in_total += width(e->input_sizes[i]);
    }
    inbuf = xmalloc(sizeof(double) * (size_t)n_in_total);
    exp_out = xmalloc(sizeof(double) * (size_t)e->out_size);
    got_flat = xmalloc(sizeof(double) * (size_t)e->out_size);

    for (c = 0; c < n_cases; c++) {
        int ok = 1, off, in_range = 1, n_tags;
        double err;
        expect_line(&r, "case");
        if (strncmp(r.line, "case ", 5) != 0 || r.line[5] == '\0') {
            fail_file(&r, "expected a 'case <id>' line, got '%.40s'", r.line);
        }
        snprintf(r.case_id, sizeof r.case_id, "%s", r.line + 5);
        if (max_cases >= 0 && c >= max_cases) { /* skip the rest of the case unread */
            while (next_line(&r) && strcmp(r.line, "end") != 0) {
            }
            if (r.line == NULL) {
                fail_file(&r, "file ends inside the case");
            }
            continue;
        }
        expect_line(&r, "tags");
        keyword(&r, "tags");
        n_tags = (int)integer(&r, "tags");
        if (n_tags > MAX_TAGS) {
            fail_file(&r, "tags: more than %d", MAX_TAGS);
        }
        for (i = 0; i < n_tags; i++) {
            t = token(&r);
            if (t == NULL) {
                fail_file(&r, "tags: fewer than %d", n_tags);
            }
            if (strcmp(t, OUT_OF_RANGE_TAG) == 0 || (ordinary_only && strcmp(t, FULL_RANGE_TAG) == 0)) {
                in_range = 0;
            }
        }
        end_of_line(&r, "tags");
        /* exactly-sized buffers, one allocation per argument */
        expect_line(&r, "in");
        keyword(&r, "in");
        read_numbers(&r, inbuf, n_in_total, "in");
        off = 0;
        for (i = 0; i < e->n_inputs; i++) {
            in[i] = xmalloc(sizeof(double) * (size_t)width(e->input_sizes[i]));
            memcpy(in[i], inbuf + off, sizeof(double) * (size_t)width(e->input_sizes[i]));
            off += width(e->input_sizes[i]);
            jac[i] = xmalloc(sizeof(double) * (size_t)e->jac_sizes[i]);
        }
        for (i = 0; i < e->n_outputs; i++) {
            out[i] = xmalloc(sizeof(double) * (size_t)width(e->output_sizes[i]));
            out2[i] = xmalloc(sizeof(double) * (size_t)width(e->output_sizes[i]));
        }
        expect_line(&r, "out");
        keyword(&r, "out");
        read_numbers(&r, exp_out, e->out_size, "out");
        expect_line(&r, "scale");
        keyword(&r, "scale");
        scale = number(&r, "scale");
        end_of_line(&r, "scale");

        expect_line(&r, "jac or nojac");
        nojac = strcmp(r.line, "nojac") == 0;
        if (!nojac) {
            for (i = 0; i < e->n_inputs; i++) {
                char want[80];
                int n = e->jac_sizes[i];
                if (i > 0) {
                    expect_line(&r, "jac");
                }
                keyword(&r, "jac");
                snprintf(want, sizeof want, "d_%s", e->input_names[i]);
                t = token(&r);
                if (t == NULL || strcmp(t, want) != 0) {
                    fail_file(&r, "expected Jacobian '%s', got '%s'", want, t == NULL ? "" : t);
                }
                jac_scale[i] = number(&r, want);
                exp_jac[i] = xmalloc(sizeof(double) * (size_t)n);
                read_numbers(&r, exp_jac[i], n, want);
            }
        }
        expect_line(&r, "end");
        if (strcmp(r.line, "end") != 0) {
            fail_file(&r, "expected 'end', got '%.40s'", r.line);
        }

        if (!in_range) {
            res->out_of_range++;
        } else {
            e->with_jacobians((const double *const *)in, out, jac);
            e->value((const double *const *)in, out2);

            /* values, of both functions */
            flatten_outputs(e, out, got_flat);
            ok &= judge(res, &res->worst_value, r.case_id, "value (with_jacobians)",
                        error_eps(got_flat, exp_out, e->out_size, scale), tol);
            flatten_outputs(e, out2, got_flat);
            ok &= judge(res, &res->worst_value, r.case_id, "value",
                        error_eps(got_flat, exp_out, e->out_size, scale), tol);
            if (nojac) {
                res->jac_not_checked++;
            } else {
                for (i = 0; i < e->n_inputs; i++) {
                    char want[80];
                    snprintf(want, sizeof want, "d_%s", e->input_names[i]);
                    err = error_eps(jac[i], exp_jac[i], e->jac_sizes[i], jac_scale[i]);
                    ok &= judge(res, &res->worst_jac, r.case_id, want, err, tol);
                }
            }
            res->judged++;
            res->passed += ok;
        }
        if (!nojac) {
            for (i = 0; i < e->n_inputs; i++) {
                free(exp_jac[i]);
            }
        }
        for (i = 0; i < e->n_inputs; i++) {
            free(in[i]);
            free(jac[i]);
        }
        for (i = 0; i < e->n_outputs; i++) {
            free(out[i]);
            free(out2[i]);
        }
        res->total++;
    }
    r.case_id[0] = '\0';
    if (next_line(&r) && r.line[0] != '\0') {
        fail_file(&r, "unexpected content after the %ld cases the header announces", n_cases);
    }
    free(inbuf);
    free(exp_out);
    free(got_flat);
    free(r.text);
}

static void usage(void)
{
    fprintf(stderr, "usage: qs_conformance [--dir DIR] [--op NAME]... [--max-cases N] [--covers full|ordinary] "
                    "[--machine]\n");
    exit(2);
}

int main(int argc, char **argv)
{
    const char *dir = "build/vectors-text";
    const char *ops[MAX_OPS];
    int n_ops = 0, machine = 0, ordinary_only = 0, i, j, failed = 0;
    long max_cases = -1, judged = 0, passed = 0, out_of_range = 0;
    char *end;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--dir") == 0 && i + 1 < argc) {
            dir = argv[++i];
        } else if (strcmp(argv[i], "--op") == 0 && i + 1 < argc) {
            if (n_ops == MAX_OPS) {
                usage();
            }
            ops[n_ops++] = argv[++i];
        } else if (strcmp(argv[i], "--max-cases") == 0 && i + 1 < argc) {
            max_cases = strtol(argv[++i], &end, 10);
            if (*end != '\0' || max_cases < 0) {
                usage();
            }
        } else if (strcmp(argv[i], "--covers") == 0 && i + 1 < argc) {
            i++;
            if (strcmp(argv[i], "ordinary") == 0) {
                ordinary_only = 1;
            } else if (strcmp(argv[i], "full") != 0) {
                usage();
            }
        } else if (strcmp(argv[i], "--machine") == 0) {
            machine = 1;
        } else {
            usage();
        }
    }
    for (j = 0; j < n_ops; j++) {
        if (qs_dispatch_find(ops[j]) == NULL) {
            fprintf(stderr, "qs_conformance: no operation '%s' in the library\n", ops[j]);
            return 2;
        }
    }
    if (!machine) {
        printf("%d-bit library, eps = %g\n", QS_DISPATCH_SCALAR_BITS, EPS);
        printf("%-24s %6s %15s %12s %12s\n", "op", "tol", "passed/judged", "value eps", "jac eps");
    }
    for (i = 0; i < qs_dispatch_count; i++) {
        const qs_dispatch_entry *e = &qs_dispatch[i];
        op_result res;
        int wanted = n_ops == 0;
        for (j = 0; j < n_ops; j++) {
            wanted |= strcmp(ops[j], e->name) == 0;
        }
        if (!wanted) {
            continue;
        }
        run_op(e, dir, max_cases, ordinary_only, &res);
        judged += res.judged;
        passed += res.passed;
        out_of_range += res.out_of_range;
        failed |= res.passed != res.judged;
        if (machine) {
            /* result <op> <passed> <total> <out of range> <worst value|-> <worst jac|-> <jac not checked>
             * <first failing case|-> (the case id is the rest of the line) */
            printf("result %s %ld %ld %ld ", e->name, res.passed, res.total, res.out_of_range);
            if (res.judged == 0) {
                printf("- ");
            } else {
                printf("%a ", res.worst_value);
            }
            if (res.worst_jac < 0) {
                printf("- ");
            } else {
                printf("%a ", res.worst_jac);
            }
            printf("%ld %s\n", res.jac_not_checked, res.first_fail[0] ? res.first_fail : "-");
        } else {
            char counts[48], jac[32];
            snprintf(counts, sizeof counts, "%ld/%ld", res.passed, res.judged);
            if (res.worst_jac < 0) {
                snprintf(jac, sizeof jac, "-");
            } else {
                snprintf(jac, sizeof jac, "%.2f", res.worst_jac);
            }
            printf("%-24s %6g %15s %12.2f %12s%s\n", e->name, res.tol, counts, res.worst_value, jac,
                   res.passed != res.judged ? "  FAIL" : "");
            if (res.jac_not_checked) {
                printf("%-24s %6s %15s (%ld cases: Jacobian near-singular, not checked)\n", "", "", "",
                       res.jac_not_checked);
            }
            if (res.out_of_range) {
                printf("%-24s %6s %15s (%ld cases out of range, not judged)\n", "", "", "", res.out_of_range);
            }
            if (res.first_fail[0]) {
                printf("    first failing case '%s' (%s): %.3g eps\n", res.first_fail, res.first_fail_what,
                       res.first_fail_err);
            }
        }
    }
    if (!machine) {
        printf("%s: %ld of %ld judged cases passed, %ld out of range\n", failed ? "FAILED" : "all conform", passed,
               judged, out_of_range);
    }
    return failed ? 1 : 0;
}
