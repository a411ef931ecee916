/* What the parts of the URDF-robot C benchmark (bench/urdf.py) offer one another.
 *
 * urdf_harness.cpp (the checks and the timing loop) links against
 *   <robot>_adapter.c     written by bench/urdf.py per robot: the generated functions of each
 *                         build flavour (portable -O3 -march=native, -DLEGDYN_OPTIMIZED, -O2)
 *                         behind one table, and the "limit" kernels (the sines and cosines of
 *                         the joint angles alone, the stores alone);
 *   adam_<robot>.c        (optional) adam-robotics' CasADi functions, generated C;
 *   urdf_pinocchio.cpp    Pinocchio's rnea, crba, aba, nonLinearEffects and frame Jacobians on
 *                         any tree (left out when LEGDYN_NO_PINOCCHIO is defined).
 */
#ifndef LEGDYN_URDF_API_H
#define LEGDYN_URDF_API_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The generated functions, restrict-free (the adapter checks them against the real header). */
typedef int (*urdf_mm_fn)(const double* q, const double* p, double* M);
typedef int (*urdf_id_fn)(const double* q, const double* v, const double* a, const double* p,
                          double* tau);
typedef int (*urdf_fd_fn)(const double* q, const double* v, const double* tau, const double* p,
                          double* a);
typedef int (*urdf_nle_fn)(const double* q, const double* v, const double* p, double* nle);
typedef int (*urdf_jac_fn)(const double* q, double* J);
/* sin and cos of the joint angles of q into s[0..ntrig-1], c[0..ntrig-1] */
typedef void (*urdf_sincos_fn)(const double* q, double* s, double* c);

typedef struct {
  const char* name;  /* "c", "c_optimized", "c_o2" */
  const char* flags; /* how this flavour was compiled */
  urdf_mm_fn mass_matrix;
  urdf_id_fn inverse_dynamics;
  urdf_fd_fn forward_dynamics;
  urdf_nle_fn nonlinear_effects;
  urdf_jac_fn frame_jacobians;
  urdf_sincos_fn sincos; /* this flavour's own sin/cos of the joint angles (NULL: none) */
} urdf_flavour;

typedef struct {
  const char* robot;
  int nq, nv, np, nf, ntrig;
  int nflavours;
  const urdf_flavour* flavours;
} urdf_robot;

extern const urdf_robot urdf_the_robot;

/* adam-robotics' CasADi functions of the robot, generated to C by CasADi (adam_<robot>.c) and
 * wrapped by bench/urdf.py: the mass matrix M(H, s) and the bias force h(H, s, v_b, s_dot),
 * BODY_FIXED representation (Pinocchio's), H the 4 x 4 base pose (column-major). */
typedef int (*urdf_adam_mm_fn)(const double* H, const double* s, double* M);
typedef int (*urdf_adam_h_fn)(const double* H, const double* s, const double* vb,
                              const double* sdot, double* h);
typedef struct {
  urdf_adam_mm_fn mass_matrix;
  urdf_adam_h_fn bias_force;
} urdf_adam;

extern const urdf_adam* const urdf_the_adam; /* NULL when adam is not built in */

/* The limit kernels (compiled -O3 -march=native, as the generated C). */
void urdf_limit_sincos_libm(size_t n, const double* a, double* s, double* c);
void urdf_limit_store(size_t n, double x, double* out);

/* urdf_pinocchio.cpp */
enum {
  UPB_CRBA_LOCAL = 0,
  UPB_CRBA_WORLD = 1,
  UPB_CRBA_LOCAL_SYMMETRISED = 2,
  UPB_RNEA = 3,
  UPB_ABA_LOCAL = 4,
  UPB_ABA_WORLD = 5,
  UPB_FRAME_JACOBIANS = 6,
  UPB_NLE = 7,
  UPB_NCASES = 8
};
const char* upb_version(void);
void* upb_load(const char* path, char* err, size_t errlen);
void upb_free(void* h);
int upb_nq(void* h);
int upb_nv(void* h);
int upb_nframes(void* h);
/* Full matrices and vectors, row-major; J: nframes x 6 x nv, LOCAL_WORLD_ALIGNED. */
void upb_crba(void* h, const double* q, int world, double* M);
void upb_rnea(void* h, const double* q, const double* v, const double* a, double* tau);
void upb_aba(void* h, const double* q, const double* v, const double* tau, int world, double* a);
void upb_nle(void* h, const double* q, const double* v, double* nle);
void upb_frame_jacobians(void* h, const double* q, double* J);
/* Seconds for `iters` calls of case `which` (UPB_*) at one state. */
double upb_time(void* h, int which, const double* q, const double* v, const double* a,
                const double* tau, size_t iters, double* sink);

#ifdef __cplusplus
}
#endif

#endif /* LEGDYN_URDF_API_H */
