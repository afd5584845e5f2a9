/* Per-op cost of the generated C (qs_*) against Eigen 3.4 (eigen_*) and, when built with
 * QS_BENCH_SOPHUS (a Sophus checkout was found), Sophus SO3 log/exp (sophus_*), in-cache loops;
 * and of the generated float32 C (qsf_*) on the same inputs rounded to float.
 *
 *   harness list                 print the kernel names
 *   harness time  NAME...        ns per element of each kernel, best of 7 rounds over them all (one line each)
 *   harness count NAME           run the kernel once over N elements (for callgrind with
 *                                --collect-atstart=no --toggle-collect=bench_run)
 *
 * Every kernel is one loop over N = 4096 elements calling the op through a function
 * pointer of its exact C signature; library functions live in other translation units,
 * so nothing is inlined into the loop.  The empty_* (double) and emptyf_* (float) kernels
 * call an empty function of the same signature the same way: their cost is subtracted from
 * every kernel that shares it.
 */
#define _POSIX_C_SOURCE 199309L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "quatspec.h"
#include "quatspecf.h"

#define N 4096

enum sig { AB_O, A_O, ABT_O, AB_OJJ, A_OJ, ABT_OJJJ, F_AB_O, F_A_O, F_ABT_O };  /* F_: float arguments */
enum in { IN_QQ, IN_QV, IN_Q, IN_PURE, IN_ROTVEC };

void eigen_multiply(const double *, const double *, double *);
void eigen_rotate(const double *, const double *, double *);
void eigen_to_matrix(const double *, double *);
void eigen_slerp(const double *, const double *, double, double *);
#ifdef QS_BENCH_SOPHUS
void sophus_log(const double *, double *);
void sophus_exp(const double *, double *);
#endif
void empty_ab_o(const double *, const double *, double *);
void empty_a_o(const double *, double *);
void empty_abt_o(const double *, const double *, double, double *);
void empty_ab_ojj(const double *, const double *, double *, double *, double *);
void empty_a_oj(const double *, double *, double *);
void empty_abt_ojjj(const double *, const double *, double, double *, double *, double *, double *);
void emptyf_ab_o(const float *, const float *, float *);
void emptyf_a_o(const float *, float *);
void emptyf_abt_o(const float *, const float *, float, float *);

typedef void (*fn_ab_o)(const double *, const double *, double *);
typedef void (*fn_a_o)(const double *, double *);
typedef void (*fn_abt_o)(const double *, const double *, double, double *);
typedef void (*fn_ab_ojj)(const double *, const double *, double *, double *, double *);
typedef void (*fn_a_oj)(const double *, double *, double *);
typedef void (*fn_abt_ojjj)(const double *, const double *, double, double *, double *, double *, double *);
typedef void (*fnf_ab_o)(const float *, const float *, float *);
typedef void (*fnf_a_o)(const float *, float *);
typedef void (*fnf_abt_o)(const float *, const float *, float, float *);

struct kernel {
    const char *name;
    enum sig sig;
    enum in in;
    int xyzw;             /* Eigen storage order */
    void (*fn)(void);
    int sa, sb, so, sj1, sj2, sj3;  /* strides in elements (doubles, or floats for F_ kernels) */
};

#define K(name, sig, in, xyzw, fn, sa, sb, so, j1, j2, j3) \
    { name, sig, in, xyzw, (void (*)(void))(fn), sa, sb, so, j1, j2, j3 }

static struct kernel kernels[] = {
    K("empty_ab_o", AB_O, IN_QQ, 0, empty_ab_o, 4, 4, 4, 0, 0, 0),
    K("empty_a_o", A_O, IN_Q, 0, empty_a_o, 4, 0, 9, 0, 0, 0),
    K("empty_abt_o", ABT_O, IN_QQ, 0, empty_abt_o, 4, 4, 4, 0, 0, 0),
    K("empty_ab_ojj", AB_OJJ, IN_QQ, 0, empty_ab_ojj, 4, 4, 4, 16, 16, 0),
    K("empty_a_oj", A_OJ, IN_Q, 0, empty_a_oj, 4, 0, 9, 36, 0, 0),
    K("empty_abt_ojjj", ABT_OJJJ, IN_QQ, 0, empty_abt_ojjj, 4, 4, 4, 16, 16, 4),
    K("qs_multiply", AB_O, IN_QQ, 0, qs_multiply, 4, 4, 4, 0, 0, 0),
    K("qs_rotate", AB_O, IN_QV, 0, qs_rotate, 4, 3, 3, 0, 0, 0),
    K("qs_to_matrix", A_O, IN_Q, 0, qs_to_matrix, 4, 0, 9, 0, 0, 0),
    K("qs_slerp_shortest", ABT_O, IN_QQ, 0, qs_slerp_shortest, 4, 4, 4, 0, 0, 0),
    K("qs_log", A_O, IN_Q, 0, qs_log, 4, 0, 4, 0, 0, 0),
    K("qs_exp", A_O, IN_PURE, 0, qs_exp, 4, 0, 4, 0, 0, 0),
    K("qs_to_rotvec", A_O, IN_Q, 0, qs_to_rotvec, 4, 0, 3, 0, 0, 0),
    K("qs_from_rotvec", A_O, IN_ROTVEC, 0, qs_from_rotvec, 3, 0, 4, 0, 0, 0),
    K("qs_multiply_with_jacobians", AB_OJJ, IN_QQ, 0, qs_multiply_with_jacobians, 4, 4, 4, 16, 16, 0),
    K("qs_rotate_with_jacobians", AB_OJJ, IN_QV, 0, qs_rotate_with_jacobians, 4, 3, 3, 12, 9, 0),
    K("qs_to_matrix_with_jacobians", A_OJ, IN_Q, 0, qs_to_matrix_with_jacobians, 4, 0, 9, 36, 0, 0),
    K("qs_slerp_shortest_with_jacobians", ABT_OJJJ, IN_QQ, 0, qs_slerp_shortest_with_jacobians, 4, 4, 4, 16, 16, 4),
    K("qs_log_with_jacobians", A_OJ, IN_Q, 0, qs_log_with_jacobians, 4, 0, 4, 16, 0, 0),
    K("qs_exp_with_jacobians", A_OJ, IN_PURE, 0, qs_exp_with_jacobians, 4, 0, 4, 16, 0, 0),
    K("qs_to_rotvec_with_jacobians", A_OJ, IN_Q, 0, qs_to_rotvec_with_jacobians, 4, 0, 3, 12, 0, 0),
    K("qs_from_rotvec_with_jacobians", A_OJ, IN_ROTVEC, 0, qs_from_rotvec_with_jacobians, 3, 0, 4, 12, 0, 0),
    K("emptyf_ab_o", F_AB_O, IN_QQ, 0, emptyf_ab_o, 4, 4, 4, 0, 0, 0),
    K("emptyf_a_o", F_A_O, IN_Q, 0, emptyf_a_o, 4, 0, 9, 0, 0, 0),
    K("emptyf_abt_o", F_ABT_O, IN_QQ, 0, emptyf_abt_o, 4, 4, 4, 0, 0, 0),
    K("qsf_multiply", F_AB_O, IN_QQ, 0, qsf_multiply, 4, 4, 4, 0, 0, 0),
    K("qsf_rotate", F_AB_O, IN_QV, 0, qsf_rotate, 4, 3, 3, 0, 0, 0),
    K("qsf_to_matrix", F_A_O, IN_Q, 0, qsf_to_matrix, 4, 0, 9, 0, 0, 0),
    K("qsf_slerp_shortest", F_ABT_O, IN_QQ, 0, qsf_slerp_shortest, 4, 4, 4, 0, 0, 0),
    K("eigen_multiply", AB_O, IN_QQ, 1, eigen_multiply, 4, 4, 4, 0, 0, 0),
    K("eigen_rotate", AB_O, IN_QV, 1, eigen_rotate, 4, 3, 3, 0, 0, 0),
    K("eigen_to_matrix", A_O, IN_Q, 1, eigen_to_matrix, 4, 0, 9, 0, 0, 0),
    K("eigen_slerp", ABT_O, IN_QQ, 1, eigen_slerp, 4, 4, 4, 0, 0, 0),
#ifdef QS_BENCH_SOPHUS
    K("sophus_log", A_O, IN_Q, 1, sophus_log, 4, 0, 3, 0, 0, 0),
    K("sophus_exp", A_O, IN_ROTVEC, 1, sophus_exp, 3, 0, 4, 0, 0, 0),
#endif
};

static double QA[N * 4], QB[N * 4], XA[N * 4], XB[N * 4], V[N * 3], PW[N * 4], RV[N * 3], T[N];
static double O[N * 9], J1[N * 36], J2[N * 16], J3[N * 4];
static float QAF[N * 4], QBF[N * 4], VF[N * 3], TF[N], OF[N * 9];  /* the same inputs rounded to float */

static unsigned long long rng = 0x9E3779B97F4A7C15ull;
static double uniform(void)
{
    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static void unit_quat(double *q)  /* Shoemake: uniform on SO(3), w first */
{
    const double u1 = uniform(), u2 = 6.283185307179586 * uniform(), u3 = 6.283185307179586 * uniform();
    const double a = sqrt(1.0 - u1), b = sqrt(u1);
    q[0] = b * cos(u3); q[1] = a * sin(u2); q[2] = a * cos(u2); q[3] = b * sin(u3);
}

static void init(void)
{
    for (int i = 0; i < N; ++i) {
        double *a = QA + 4 * i, *b = QB + 4 * i;
        unit_quat(a); unit_quat(b);
        for (int k = 0; k < 4; ++k) { XA[4 * i + k] = a[(k + 1) % 4]; XB[4 * i + k] = b[(k + 1) % 4]; }
        for (int k = 0; k < 3; ++k) V[3 * i + k] = 2.0 * uniform() - 1.0;
        /* exp input: pure quaternion, half-angle up to pi/2 (rotation angle up to pi);
         * from_rotvec / Sophus exp input: the rotation vector of the same rotation */
        double r[3], n2 = 0.0;
        for (int k = 0; k < 3; ++k) { r[k] = 2.0 * uniform() - 1.0; n2 += r[k] * r[k]; }
        const double s = 1.5707963267948966 * uniform() / sqrt(n2);
        PW[4 * i] = 0.0;
        for (int k = 0; k < 3; ++k) { PW[4 * i + 1 + k] = s * r[k]; RV[3 * i + k] = 2.0 * s * r[k]; }
        T[i] = uniform();
        for (int k = 0; k < 4; ++k) { QAF[4 * i + k] = (float)a[k]; QBF[4 * i + k] = (float)b[k]; }
        for (int k = 0; k < 3; ++k) VF[3 * i + k] = (float)V[3 * i + k];
        TF[i] = (float)T[i];
    }
}

static struct kernel *find(const char *name)
{
    for (size_t i = 0; i < sizeof kernels / sizeof kernels[0]; ++i)
        if (strcmp(kernels[i].name, name) == 0) return &kernels[i];
    fprintf(stderr, "harness: no kernel %s\n", name);
    exit(2);
}

__attribute__((noinline)) void bench_run(const struct kernel *k)
{
    const double *a, *b = NULL;
    switch (k->in) {
    case IN_QQ: a = k->xyzw ? XA : QA; b = k->xyzw ? XB : QB; break;
    case IN_QV: a = k->xyzw ? XA : QA; b = V; break;
    case IN_Q: a = k->xyzw ? XA : QA; break;
    case IN_ROTVEC: a = RV; break;
    default: a = PW; break;
    }
    const float *af = QAF, *bf = k->in == IN_QV ? VF : QBF;  /* float kernels: IN_QQ, IN_QV or IN_Q only */
    const int sa = k->sa, sb = k->sb, so = k->so, s1 = k->sj1, s2 = k->sj2, s3 = k->sj3;
    switch (k->sig) {
    case AB_O: { fn_ab_o f = (fn_ab_o)k->fn;
        for (int i = 0; i < N; ++i) f(a + i * sa, b + i * sb, O + i * so);
        break; }
    case A_O: { fn_a_o f = (fn_a_o)k->fn;
        for (int i = 0; i < N; ++i) f(a + i * sa, O + i * so);
        break; }
    case ABT_O: { fn_abt_o f = (fn_abt_o)k->fn;
        for (int i = 0; i < N; ++i) f(a + i * sa, b + i * sb, T[i], O + i * so);
        break; }
    case AB_OJJ: { fn_ab_ojj f = (fn_ab_ojj)k->fn;
        for (int i = 0; i < N; ++i) f(a + i * sa, b + i * sb, O + i * so, J1 + i * s1, J2 + i * s2);
        break; }
    case A_OJ: { fn_a_oj f = (fn_a_oj)k->fn;
        for (int i = 0; i < N; ++i) f(a + i * sa, O + i * so, J1 + i * s1);
        break; }
    case ABT_OJJJ: { fn_abt_ojjj f = (fn_abt_ojjj)k->fn;
        for (int i = 0; i < N; ++i) f(a + i * sa, b + i * sb, T[i], O + i * so, J1 + i * s1, J2 + i * s2, J3 + i * s3);
        break; }
    case F_AB_O: { fnf_ab_o f = (fnf_ab_o)k->fn;
        for (int i = 0; i < N; ++i) f(af + i * sa, bf + i * sb, OF + i * so);
        break; }
    case F_A_O: { fnf_a_o f = (fnf_a_o)k->fn;
        for (int i = 0; i < N; ++i) f(af + i * sa, OF + i * so);
        break; }
    case F_ABT_O: { fnf_abt_o f = (fnf_abt_o)k->fn;
        for (int i = 0; i < N; ++i) f(af + i * sa, bf + i * sb, TF[i], OF + i * so);
        break; }
    }
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv)
{
    if (argc < 2) { fprintf(stderr, "usage: harness list|time NAME...|count NAME\n"); return 2; }
    init();
    if (strcmp(argv[1], "list") == 0) {
        for (size_t i = 0; i < sizeof kernels / sizeof kernels[0]; ++i) puts(kernels[i].name);
        return 0;
    }
    if (strcmp(argv[1], "count") == 0 && argc == 3) {
        bench_run(find(argv[2]));
        return 0;
    }
    if (strcmp(argv[1], "time") == 0) {
        /* Rounds over all the kernels, best of ROUNDS each: a kernel and the empty one it is
         * compared with are timed seconds apart at most, so a burst of load on this shared
         * machine reaches both (timing each kernel's 7 runs back to back let it hit one). */
        enum { ROUNDS = 7, MAX_KERNELS = 64 };
        const int n = argc - 2;
        if (n > MAX_KERNELS) { fprintf(stderr, "harness: at most %d kernels per run\n", MAX_KERNELS); return 2; }
        const struct kernel *ks[MAX_KERNELS];
        int reps[MAX_KERNELS];
        double best[MAX_KERNELS];
        for (int j = 0; j < n; ++j) {
            ks[j] = find(argv[j + 2]);
            bench_run(ks[j]);  /* warm caches, branch predictors and lazy binding */
            const double t0 = now();
            bench_run(ks[j]);
            const double once = now() - t0;
            reps[j] = once < 2e-3 ? (int)(2e-3 / (once > 1e-7 ? once : 1e-7)) + 1 : 1;
            best[j] = 1e30;
        }
        for (int r = 0; r < ROUNDS; ++r) {
            for (int j = 0; j < n; ++j) {
                const double t0 = now();
                for (int i = 0; i < reps[j]; ++i) bench_run(ks[j]);
                const double dt = (now() - t0) / reps[j];
                if (dt < best[j]) best[j] = dt;
            }
        }
        for (int j = 0; j < n; ++j) printf("%s %.4f\n", ks[j]->name, 1e9 * best[j] / N);
        return 0;
    }
    fprintf(stderr, "harness: bad arguments\n");
    return 2;
}
