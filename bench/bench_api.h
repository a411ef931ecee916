/* What the parts of the C benchmark harness (bench/run.py) offer one another.
 *
 * harness_main.cpp (the timing loop and the checks) links against
 *   bench_kernels.c      the generated-code side, compiled with the generated header: the
 *                        "limit" kernels (16 sin/cos pairs alone, 484 stores alone) and the
 *                        optional optimised mass-matrix flavour;
 *   pinocchio_harness.cpp  the Pinocchio side (left out when LEGDYN_NO_PINOCCHIO is defined).
 * The generated functions themselves are declared in harness_main.cpp (restrict-free, as C++
 * needs); bench_kernels.c checks those declarations against the real header at compile time.
 */
#ifndef LEGDYN_BENCH_API_H
#define LEGDYN_BENCH_API_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* bench_kernels.c */
void legdyn_limit_sincos(const double* q, double* out); /* sin, cos of q[6..21] into out[32] */
void legdyn_limit_store(double x, double* M);           /* 484 computed stores into M */
void legdyn_limit_memset(double* M);                    /* 484 doubles zeroed by memset */
typedef int (*legdyn_mass_matrix_fn)(const double* q, const double* p, double* M);
extern const legdyn_mass_matrix_fn legdyn_opt_mass_matrix; /* NULL when there is none */
extern const char* const legdyn_opt_mass_matrix_name;
/* The optimised flavour's batches (AoS, as quadruped_mass_matrix_batch; SoA: entry k of state
 * s of q at q[k * q_ld + s], p shared with p_ld = 0, M[k * n + s]) and its sin/cos of q[6..21]
 * into out[0..15], out[16..31]; NULL when the flavour has none. */
typedef int (*legdyn_mass_matrix_batch_fn)(size_t n, const double* q, size_t q_stride,
                                           const double* p, size_t p_stride, double* M);
typedef void (*legdyn_sincos_fn)(const double* q, double* out);
extern const legdyn_mass_matrix_batch_fn legdyn_opt_mass_matrix_batch;
extern const legdyn_mass_matrix_batch_fn legdyn_opt_mass_matrix_batch_soa;
extern const legdyn_sincos_fn legdyn_opt_limit_sincos;

/* pinocchio_harness.cpp */
const char* pinb_version(void);
void* pinb_load(const char* path, char* err, size_t errlen);
void pinb_free(void* h);
int pinb_nq(void* h);
int pinb_nv(void* h);
void pinb_crba(void* h, const double* q, int world, double* M);
void pinb_rnea(void* h, const double* q, const double* v, const double* a, double* tau);
double pinb_time_crba(void* h, const double* qs, size_t nstates, size_t iters, int world,
                      double* sink);
double pinb_time_crba_copy(void* h, const double* qs, size_t nstates, int world, double* M,
                           double* sink);
double pinb_time_rnea(void* h, const double* qs, const double* vs, const double* as, size_t nstates,
                      size_t iters, double* sink);

#ifdef __cplusplus
}
#endif

#endif /* LEGDYN_BENCH_API_H */
