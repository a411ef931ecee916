/* The derivatives in the URDF-robot C benchmark (bench/urdf.py), beside urdf_api.h (kept apart
 * so that the objects built from urdf_api.h alone, Pinocchio's among them, stay cached).
 *
 * <robot>_adapter.c      defines urdf_the_derivatives: each flavour's
 *                        inverse_dynamics_derivatives and forward_dynamics_derivatives, in the
 *                        order of urdf_the_robot.flavours, or NULL for a model built without
 *                        them;
 * urdf_pinocchio_derivatives.cpp  urdf_pinocchio.cpp and Pinocchio's computeRNEADerivatives and
 *                        computeABADerivatives (linked into the harness of a model with
 *                        derivatives, which is compiled with -DURDF_DERIVATIVES).
 */
#ifndef LEGDYN_URDF_DERIVATIVES_API_H
#define LEGDYN_URDF_DERIVATIVES_API_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The generated derivatives (a model built with derivatives=True): nv x nv each, row-major. */
typedef int (*urdf_idd_fn)(const double* q, const double* v, const double* a, const double* p,
                           double* dtau_dq, double* dtau_dv);
typedef int (*urdf_fdd_fn)(const double* q, const double* v, const double* tau, const double* p,
                           double* da_dq, double* da_dv, double* da_dtau);

typedef struct {
  urdf_idd_fn inverse_dynamics_derivatives;
  urdf_fdd_fn forward_dynamics_derivatives;
} urdf_derivative_flavour;

/* One per flavour of urdf_the_robot, or NULL: the model has no derivatives. */
extern const urdf_derivative_flavour* const urdf_the_derivatives;

/* urdf_pinocchio_derivatives.cpp: computeRNEADerivatives at (q, v, a) and
 * computeABADerivatives at (q, v, tau), full nv x nv matrices, row-major (Minv symmetrised:
 * Pinocchio fills its upper triangle); and the seconds for `iters` calls of
 * computeRNEADerivatives (which = 0) or computeABADerivatives (which = 1) alone. */
void upb_rnea_derivatives(void* h, const double* q, const double* v, const double* a,
                          double* dtau_dq, double* dtau_dv);
void upb_aba_derivatives(void* h, const double* q, const double* v, const double* tau,
                         double* ddq_dq, double* ddq_dv, double* Minv);
double upb_time_derivatives(void* h, int which, const double* q, const double* v,
                            const double* a, const double* tau, size_t iters, double* sink);

#ifdef __cplusplus
}
#endif

#endif /* LEGDYN_URDF_DERIVATIVES_API_H */
