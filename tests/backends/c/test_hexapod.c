/* A C program, no Python: calls the generated hexapod C functions and checks known values.
 * Built and run by tests/backends/test_c_sources.py, which writes hexapod_defaults.h (the
 * model's default parameter vector, HEXAPOD_DEFAULTS, from default_params()); by hand:
 *   python -c "from generated.numpy import hexapod as h; print('static const double \
 *     HEXAPOD_DEFAULTS[] = {' + ', '.join(map(repr, h.default_params())) + '};')" \
 *     > hexapod_defaults.h
 *   gcc -std=c99 -O2 -Wall -Wextra -Wpedantic -Werror -I. -Igenerated/c \
 *       tests/backends/c/test_hexapod.c generated/c/hexapod.c -lm && ./a.out            */
#include <math.h>
#include <stdio.h>

#include "hexapod.h"
#include "hexapod_defaults.h"

static int failures = 0;

static void expect_near(const char *what, double got, double want, double tol) {
  if (!(fabs(got - want) <= tol)) {
    printf("FAIL %s: got %.17g, want %.17g\n", what, got, want);
    ++failures;
  }
}

int main(void) {
  /* The model's default parameters, in the header's order: m, I_x, I_y, I_z, g, k_1..6,
   * l0_1..6, d_alpha, d_beta, d_gamma, c_leg. */
  expect_near("parameter count", (double)(sizeof HEXAPOD_DEFAULTS / sizeof HEXAPOD_DEFAULTS[0]),
              HEXAPOD_N_PARAMS, 0);
  double p[HEXAPOD_N_PARAMS];
  for (int i = 0; i < HEXAPOD_N_PARAMS; ++i) p[i] = HEXAPOD_DEFAULTS[i];
  const double g = p[4];
  expect_near("default g", g, 9.81, 0);

  /* A level body at rest with no actuation falls with g along +z (NED). */
  const double eta[6] = {0, 0, -0.5, 0, 0, 0.3};
  const double nu[6] = {0, 0, 0, 0, 0, 0};
  const double tau_A[6] = {0, 0, 0, 0, 0, 0};
  double nu_dot[6];
  int status = hexapod_body_dynamics(eta, nu, tau_A, p, nu_dot);
  expect_near("status", status, 0, 0);
  expect_near("w_dot = g", nu_dot[2], g, 1e-15);
  for (int i = 0; i < 6; ++i) {
    if (i != 2) expect_near("nu_dot = 0", nu_dot[i], 0.0, 1e-15);
  }

  /* Pure yaw rate: psi_dot = r when level. */
  const double nu_r[6] = {0, 0, 0, 0, 0, 1.5};
  double eta_dot[6];
  status = hexapod_kinematics(eta, nu_r, eta_dot);
  expect_near("kinematics status", status, 0, 0);
  expect_near("psi_dot = r", eta_dot[5], 1.5, 1e-15);

  /* Gimbal lock: pitch = 90 deg returns the guard's status (100). */
  const double locked[6] = {0, 0, 0, 0, 1.5707963267948966, 0};
  status = hexapod_kinematics(locked, nu_r, eta_dot);
  expect_near("gimbal lock status", status, 100, 0);

  /* NaN in the second input returns 2. */
  double bad[6] = {0, 0, 0, 0, 0, 0};
  bad[3] = NAN;
  status = hexapod_body_dynamics(eta, bad, tau_A, p, nu_dot);
  expect_near("NaN status", status, 2, 0);

  /* Batch of 3 with shared parameters (stride 0). */
  const double etas[18] = {0, 0, -0.5, 0, 0, 0, 0, 0, -0.5, 0, 0, 1, 0, 0, -0.5, 0, 0, 2};
  const double nus[18] = {0};
  const double taus[18] = {0};
  double out[18];
  status = hexapod_body_dynamics_batch(3, etas, 6, nus, 6, taus, 6, p, 0, out);
  expect_near("batch status", status, 0, 0);
  expect_near("batch w_dot", out[2 * 6 + 2], g, 1e-15);

  if (failures == 0) printf("test_hexapod.c: all checks passed\n");
  return failures == 0 ? 0 : 1;
}
