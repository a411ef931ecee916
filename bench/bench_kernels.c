/* The generated-code side of the C benchmark harness (see bench_api.h), compiled like the
 * generated C (C99, the same flags) and with its real header:
 *
 * - the "limit" of the floating-base mass matrix: what no generated M(q) can avoid, timed apart:
 *   the 16 sin/cos pairs of the joint angles, and storing the 484 outputs (with memset, the
 *   fastest store there is; the older kernel computing each stored value is kept beside it);
 * - compile-time checks that the restrict-free declarations in harness_main.cpp are the
 *   generated functions' real signatures;
 * - the optimised mass-matrix flavour, when bench/cbuild.py found one (LEGDYN_OPT_FN,
 *   declared in LEGDYN_OPT_HEADER), else a null pointer.
 */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "bench_api.h"
#include "quadruped.h"
#ifdef LEGDYN_OPT_HEADER
#include LEGDYN_OPT_HEADER
#endif

/* The harness calls these through restrict-free prototypes: same types (a parameter's own
 * qualifiers are not part of a function's type), checked here with the header in view. */
typedef int (*mm_fn)(const double*, const double*, double*);
typedef int (*mmb_fn)(size_t, const double*, size_t, const double*, size_t, double*);
typedef int (*id_fn)(const double*, const double*, const double*, const double*, double*);
static const mm_fn check_mm = quadruped_mass_matrix;
static const mmb_fn check_mmb = quadruped_mass_matrix_batch;
static const id_fn check_id = quadruped_inverse_dynamics;
const void* legdyn_signature_checks[3] = {(const void*)&check_mm, (const void*)&check_mmb,
                                          (const void*)&check_id};

#ifdef LEGDYN_OPT_FN
#define LEGDYN_STR2(x) #x
#define LEGDYN_STR(x) LEGDYN_STR2(x)
const legdyn_mass_matrix_fn legdyn_opt_mass_matrix = LEGDYN_OPT_FN;
const char* const legdyn_opt_mass_matrix_name = LEGDYN_STR(LEGDYN_OPT_FN);
#else
const legdyn_mass_matrix_fn legdyn_opt_mass_matrix = NULL;
const char* const legdyn_opt_mass_matrix_name = "";
#endif
#ifdef LEGDYN_OPT_MACRO_FLAVOUR /* quadruped_optimized.c: the generated C under LEGDYN_OPTIMIZED */
void legdyn_limit_sincos_optimized(const double* q, double* out);
const legdyn_mass_matrix_batch_fn legdyn_opt_mass_matrix_batch =
    quadruped_mass_matrix_batch_optimized;
const legdyn_mass_matrix_batch_fn legdyn_opt_mass_matrix_batch_soa =
    quadruped_mass_matrix_batch_soa_optimized;
const legdyn_sincos_fn legdyn_opt_limit_sincos = legdyn_limit_sincos_optimized;
#else
const legdyn_mass_matrix_batch_fn legdyn_opt_mass_matrix_batch = NULL;
const legdyn_mass_matrix_batch_fn legdyn_opt_mass_matrix_batch_soa = NULL;
const legdyn_sincos_fn legdyn_opt_limit_sincos = NULL;
#endif

#if QUADRUPED_N_PARAMS < 1
#error "quadruped.h without parameters?"
#endif

void legdyn_limit_sincos(const double* restrict q, double* restrict out) {
  for (int j = 0; j < 16; ++j) {
    out[2 * j] = sin(q[6 + j]);
    out[2 * j + 1] = cos(q[6 + j]);
  }
}

void legdyn_limit_store(double x, double* restrict M) {
  for (int k = 0; k < 484; ++k) {
    M[k] = x * (double)(k + 1);
  }
}

void legdyn_limit_memset(double* restrict M) { memset(M, 0, 484 * sizeof(double)); }
