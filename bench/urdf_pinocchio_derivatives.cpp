// Pinocchio's RNEA and ABA derivatives for the URDF-robot benchmark (bench/urdf.py): the
// object of urdf_pinocchio.cpp (included whole, so its model reader is the same) with
// computeRNEADerivatives and computeABADerivatives (Carpentier & Mansard, "Analytical
// Derivatives of Rigid Body Dynamics Algorithms", 2018), timed in C++. Linked, instead of
// urdf_pinocchio.cpp's object, into the harness of a model built with derivatives.

#include "urdf_pinocchio.cpp"

#include "pinocchio/algorithm/aba-derivatives.hpp"
#include "pinocchio/algorithm/rnea-derivatives.hpp"
#include "urdf_derivatives_api.h"

namespace {

void store_rows(const Eigen::MatrixXd& A, int nv, double* out) {
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j < nv; ++j) out[i * nv + j] = A(i, j);
}

}  // namespace

extern "C" {

void upb_rnea_derivatives(void* h, const double* q, const double* v, const double* a,
                          double* dtau_dq, double* dtau_dv) {
  auto* u = static_cast<Upb*>(h);
  const int nq = u->model.nq, nv = u->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), av(a, nv);
  pinocchio::computeRNEADerivatives(u->model, *u->data, qv, vv, av);
  store_rows(u->data->dtau_dq, nv, dtau_dq);
  store_rows(u->data->dtau_dv, nv, dtau_dv);
}

void upb_aba_derivatives(void* h, const double* q, const double* v, const double* tau,
                         double* ddq_dq, double* ddq_dv, double* Minv) {
  auto* u = static_cast<Upb*>(h);
  const int nq = u->model.nq, nv = u->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), tv(tau, nv);
  pinocchio::computeABADerivatives(u->model, *u->data, qv, vv, tv);
  store_rows(u->data->ddq_dq, nv, ddq_dq);
  store_rows(u->data->ddq_dv, nv, ddq_dv);
  store_full(u->data->Minv, nv, Minv);  // the upper triangle, mirrored
}

double upb_time_derivatives(void* h, int which, const double* q, const double* v,
                            const double* a, const double* tau, size_t iters, double* sink) {
  auto* u = static_cast<Upb*>(h);
  const pinocchio::Model& model = u->model;
  pinocchio::Data& data = *u->data;
  const int nq = model.nq, nv = model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), av(a, nv), tv(tau, nv);
  double s = 0.0;
  const double t0 = now_s();
  if (which == 0) {
    for (size_t i = 0; i < iters; ++i) {
      pinocchio::computeRNEADerivatives(model, data, qv, vv, av);
      s += data.dtau_dq(static_cast<int>(i % nv), 0) + data.dtau_dv(0, static_cast<int>(i % nv));
    }
  } else if (which == 1) {
    for (size_t i = 0; i < iters; ++i) {
      pinocchio::computeABADerivatives(model, data, qv, vv, tv);
      s += data.ddq_dq(static_cast<int>(i % nv), 0) + data.Minv(0, static_cast<int>(i % nv));
    }
  } else {
    return -1.0;
  }
  const double t1 = now_s();
  *sink += s;
  return t1 - t0;
}

}  // extern "C"
