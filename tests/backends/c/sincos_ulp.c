/* The optimised flavour's sin/cos against libm, in units in the last place.
 *
 * Built by tests/backends/test_c_optimized.py with -DLEGDYN_OPTIMIZED and the generated hexapod.c
 * included (its legdyn_sincos is static). Angles: uniform on [-R, R] for R = 1, 4, 100, 1e4
 * and LEGDYN_SINCOS_RANGE; the doubles next to k pi/4 for |k| <= 4096 (the ends of the
 * reduction's intervals, and the zeros of sin and cos); tiny, zero and signed values; and a
 * few beyond the range (which must equal libm exactly). Prints one line:
 *   samples N sin_max_ulp S cos_max_ulp C beyond_equal 0|1
 */
#include <float.h>
#include <stdint.h>
#include <stdio.h>

#include "hexapod.c"

static double ulp_of(double y) {
  const double a = fabs(y);
  const double up = nextafter(a, INFINITY);
  return a == 0.0 ? nextafter(0.0, 1.0) : up - a;
}

static double ulps(double got, double want) { return fabs(got - want) / ulp_of(want); }

static uint64_t state = 0x9E3779B97F4A7C15u;
static double uniform(double lo, double hi) {
  state ^= state << 13;
  state ^= state >> 7;
  state ^= state << 17;
  return lo + (hi - lo) * ((double)(state >> 11) / 9007199254740992.0);
}

#define BLOCK 64
static double worst_s = 0.0, worst_c = 0.0;
static long count = 0;

static void check(const double* a, size_t n) {
  double s[BLOCK], c[BLOCK];
  legdyn_sincos(n, a, s, c);
  for (size_t i = 0; i < n; ++i) {
    const double es = ulps(s[i], sin(a[i])), ec = ulps(c[i], cos(a[i]));
    if (es > worst_s) worst_s = es;
    if (ec > worst_c) worst_c = ec;
    ++count;
  }
}

int main(void) {
  double a[BLOCK];
  const double ranges[] = {1.0, 4.0, 100.0, 1.0e4, LEGDYN_SINCOS_RANGE};
  for (size_t r = 0; r < sizeof ranges / sizeof ranges[0]; ++r) {
    for (int b = 0; b < 4000; ++b) {
      for (int i = 0; i < BLOCK; ++i) a[i] = uniform(-ranges[r], ranges[r]);
      check(a, BLOCK);
    }
  }
  size_t m = 0;
  for (int k = -4096; k <= 4096; ++k) {
    const double x = k * (3.14159265358979323846 / 4.0);
    const double near[4] = {nextafter(x, -INFINITY), x, nextafter(x, INFINITY),
                            nextafter(nextafter(x, INFINITY), INFINITY)};
    for (int j = 0; j < 4; ++j) {
      a[m++] = near[j];
      if (m == BLOCK) {
        check(a, m);
        m = 0;
      }
    }
  }
  const double special[] = {0.0, -0.0, DBL_MIN, -DBL_MIN, 1e-300, -1e-300, 1e-9, -1e-9,
                            0.785398163397448279, -0.785398163397448279, 2.35619449019234484,
                            LEGDYN_SINCOS_RANGE, -LEGDYN_SINCOS_RANGE};
  for (size_t i = 0; i < sizeof special / sizeof special[0]; ++i) a[m++] = special[i];
  check(a, m);
  /* Beyond the range: libm's own results. Odd counts exercise the partial last group. */
  const double beyond[5] = {2.0e6, -3.5e7, 1.0e300, 0.5, -0.25};
  double s[5], c[5];
  legdyn_sincos(5, beyond, s, c);
  int equal = 1;
  for (int i = 0; i < 3; ++i) equal &= s[i] == sin(beyond[i]) && c[i] == cos(beyond[i]);
  printf("samples %ld sin_max_ulp %.3f cos_max_ulp %.3f beyond_equal %d\n", count, worst_s,
         worst_c, equal);
  return 0;
}
