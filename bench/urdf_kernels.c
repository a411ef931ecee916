/* The "limit" kernels of the URDF-robot benchmark (see urdf_api.h), compiled like the generated
 * C (C99, -O3 -march=native): what no generated function can avoid, timed apart.
 *
 * - urdf_limit_sincos_libm: the sine and cosine of n angles with libm, as the portable flavour
 *   of the generated C computes them (one loop over the joint angles of q);
 * - urdf_limit_store: n stores of distinct values, the outputs of a function.
 */
#include <math.h>
#include <stddef.h>

#include "urdf_api.h"

void urdf_limit_sincos_libm(size_t n, const double* restrict a, double* restrict s,
                            double* restrict c) {
  for (size_t i = 0; i < n; ++i) {
    s[i] = sin(a[i]);
    c[i] = cos(a[i]);
  }
}

void urdf_limit_store(size_t n, double x, double* restrict out) {
  for (size_t k = 0; k < n; ++k) {
    out[k] = x * (double)(k + 1);
  }
}
