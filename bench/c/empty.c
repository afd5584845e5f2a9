/* Empty-loop baselines for bench/c/harness.c: one per call signature, in their own
 * translation unit so the call cannot be inlined away (the library functions are not
 * inlined either).  Subtracted from every library figure with the same signature. */
#define NOINLINE __attribute__((noinline))
NOINLINE void empty_ab_o(const double *a, const double *b, double *o) { (void)a; (void)b; (void)o; }
NOINLINE void empty_a_o(const double *a, double *o) { (void)a; (void)o; }
NOINLINE void empty_abt_o(const double *a, const double *b, double t, double *o) { (void)a; (void)b; (void)t; (void)o; }
NOINLINE void empty_ab_ojj(const double *a, const double *b, double *o, double *j1, double *j2)
{ (void)a; (void)b; (void)o; (void)j1; (void)j2; }
NOINLINE void empty_a_oj(const double *a, double *o, double *j1) { (void)a; (void)o; (void)j1; }
NOINLINE void empty_abt_ojjj(const double *a, const double *b, double t, double *o, double *j1, double *j2, double *j3)
{ (void)a; (void)b; (void)t; (void)o; (void)j1; (void)j2; (void)j3; }
NOINLINE void emptyf_ab_o(const float *a, const float *b, float *o) { (void)a; (void)b; (void)o; }
NOINLINE void emptyf_a_o(const float *a, float *o) { (void)a; (void)o; }
NOINLINE void emptyf_abt_o(const float *a, const float *b, float t, float *o) { (void)a; (void)b; (void)t; (void)o; }
