/* Per-call time of hexapod_body_dynamics in C alone (no Python), printed, never asserted.
 * Built and run by bench/test_bench_hexapod.py and bench/run.py (make bench); argv[1]: calls. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "hexapod.h"

int main(int argc, char** argv) {
  double p[HEXAPOD_N_PARAMS] = {7.0, 0.03, 0.17, 0.19, 9.81};
  double eta[6] = {0.1, 0.2, -0.15, 0.05, -0.03, 0.4};
  double nu[6] = {0.3, 0.01, 0.0, 0.02, -0.01, 0.1};
  double tau[6] = {1.0, 0.0, -60.0, 0.1, 0.2, 0.3};
  double out[6];
  const long n = argc > 1 ? atol(argv[1]) : 20000000; /* calls (bench/run.py passes fewer) */
  double sink = 0.0;
  struct timespec a, b;
  clock_gettime(CLOCK_MONOTONIC, &a);
  for (long i = 0; i < n; ++i) {
    eta[5] = 1e-9 * (double)i; /* defeat hoisting */
    hexapod_body_dynamics(eta, nu, tau, p, out);
    sink += out[0];
  }
  clock_gettime(CLOCK_MONOTONIC, &b);
  double ns = ((double)(b.tv_sec - a.tv_sec) * 1e9 + (double)(b.tv_nsec - a.tv_nsec)) / (double)n;
  printf("hexapod_body_dynamics (C, -O2): %.1f ns per call (checksum %g)\n", ns, sink);
  return 0;
}
