// The Pinocchio anchor of the benchmark (bench/run.py): crba and rnea timed in C++.
//
// Header-only use of the pin wheel's Pinocchio (and the Eigen 3.4 headers that the casadi wheel
// ships): nothing of the wheel's precompiled libpinocchio is linked, so this file and the rest of
// the harness can be built with -O3 -march=native without an ABI (Eigen layout) mismatch.
//
// The model is not parsed from URDF here (the URDF parser lives in the wheel's compiled
// libpinocchio_parsers): bench/run.py loads the URDF with Pinocchio in Python and writes the
// joint tree out as text (one line a joint: type, parent, placement, inertia), which pinb_load
// rebuilds with Model::addJoint / appendBodyToJoint. The harness then checks, state by state,
// that crba here equals the generated quadruped_mass_matrix (and rnea the inverse dynamics)
// before anything is timed.
//
// This object does not depend on the generated C, so it is compiled once (about a minute and a
// half) and cached by bench/cbuild.py; the generated code is linked in beside it.

#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "pinocchio/multibody.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/rnea.hpp"

#include "bench_api.h"

namespace {

struct PinBench {
  pinocchio::Model model;
  pinocchio::Data* data = nullptr;
};

double now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

inline void store_symmetric(const Eigen::MatrixXd& M, int nv, double* out) {
  // data.M holds the upper triangle (col-major); out is the full matrix, row-major.
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < nv; ++j) {
      out[i * nv + j] = i <= j ? M(i, j) : M(j, i);
    }
  }
}

}  // namespace

extern "C" {

const char* pinb_version(void) { return PINOCCHIO_VERSION; }

void* pinb_load(const char* path, char* err, size_t errlen) {
  std::ifstream in(path);
  if (!in) {
    std::snprintf(err, errlen, "cannot open %s", path);
    return nullptr;
  }
  std::string magic;
  int version = 0, n = 0;
  std::string word;
  in >> magic >> version >> word >> n;
  if (magic != "pinocchio-model" || version != 1 || word != "njoints" || n <= 0) {
    std::snprintf(err, errlen, "%s: not a pinocchio-model 1 file", path);
    return nullptr;
  }
  auto* pb = new PinBench();
  for (int k = 0; k < n; ++k) {
    std::string tag, name, type;
    long parent = -1;
    in >> tag >> name >> type >> parent;
    if (tag != "joint" || !in) {
      std::snprintf(err, errlen, "%s: joint %d unreadable", path, k + 1);
      delete pb;
      return nullptr;
    }
    Eigen::Matrix3d R, I;
    Eigen::Vector3d t, c;
    double mass = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) in >> R(i, j);
    for (int i = 0; i < 3; ++i) in >> t(i);
    in >> mass;
    for (int i = 0; i < 3; ++i) in >> c(i);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) in >> I(i, j);
    if (!in) {
      std::snprintf(err, errlen, "%s: joint %s: numbers unreadable", path, name.c_str());
      delete pb;
      return nullptr;
    }
    const pinocchio::SE3 placement(R, t);
    pinocchio::JointIndex id;
    const auto p = static_cast<pinocchio::JointIndex>(parent);
    if (type == "JointModelFreeFlyer") {
      id = pb->model.addJoint(p, pinocchio::JointModelFreeFlyer(), placement, name);
    } else if (type == "JointModelRX") {
      id = pb->model.addJoint(p, pinocchio::JointModelRX(), placement, name);
    } else if (type == "JointModelRY") {
      id = pb->model.addJoint(p, pinocchio::JointModelRY(), placement, name);
    } else if (type == "JointModelRZ") {
      id = pb->model.addJoint(p, pinocchio::JointModelRZ(), placement, name);
    } else {
      std::snprintf(err, errlen, "%s: joint %s: type %s not supported", path, name.c_str(),
                    type.c_str());
      delete pb;
      return nullptr;
    }
    const pinocchio::Inertia inertia(mass, c, pinocchio::Symmetric3(I));
    pb->model.appendBodyToJoint(id, inertia, pinocchio::SE3::Identity());
  }
  pb->data = new pinocchio::Data(pb->model);
  return pb;
}

void pinb_free(void* h) {
  auto* pb = static_cast<PinBench*>(h);
  if (pb) {
    delete pb->data;
    delete pb;
  }
}

int pinb_nq(void* h) { return static_cast<PinBench*>(h)->model.nq; }
int pinb_nv(void* h) { return static_cast<PinBench*>(h)->model.nv; }

void pinb_crba(void* h, const double* q, int world, double* M) {
  auto* pb = static_cast<PinBench*>(h);
  const Eigen::Map<const Eigen::VectorXd> qv(q, pb->model.nq);
  pinocchio::crba(pb->model, *pb->data, qv,
                  world ? pinocchio::Convention::WORLD : pinocchio::Convention::LOCAL);
  store_symmetric(pb->data->M, pb->model.nv, M);
}

void pinb_rnea(void* h, const double* q, const double* v, const double* a, double* tau) {
  auto* pb = static_cast<PinBench*>(h);
  const int nq = pb->model.nq, nv = pb->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), av(a, nv);
  const Eigen::VectorXd& t = pinocchio::rnea(pb->model, *pb->data, qv, vv, av);
  for (int i = 0; i < nv; ++i) tau[i] = t(i);
}

double pinb_time_crba(void* h, const double* qs, size_t nstates, size_t iters, int world,
                      double* sink) {
  auto* pb = static_cast<PinBench*>(h);
  const pinocchio::Model& model = pb->model;
  pinocchio::Data& data = *pb->data;
  const int nq = model.nq, nv = model.nv;
  const auto conv = world ? pinocchio::Convention::WORLD : pinocchio::Convention::LOCAL;
  double s = 0.0;
  size_t k = 0;
  const double t0 = now_s();
  for (size_t i = 0; i < iters; ++i) {
    const Eigen::Map<const Eigen::VectorXd> qv(qs + k * nq, nq);
    pinocchio::crba(model, data, qv, conv);
    s += data.M(0, static_cast<int>(i % nv));
    if (++k == nstates) k = 0;
  }
  const double t1 = now_s();
  *sink += s;
  return t1 - t0;
}

double pinb_time_crba_copy(void* h, const double* qs, size_t nstates, int world, double* M,
                           double* sink) {
  // One pass over nstates states, each crba then its full matrix stored (row-major) into
  // M + k nv^2: the same job as one call of quadruped_mass_matrix_batch.
  auto* pb = static_cast<PinBench*>(h);
  const pinocchio::Model& model = pb->model;
  pinocchio::Data& data = *pb->data;
  const int nq = model.nq, nv = model.nv;
  const auto conv = world ? pinocchio::Convention::WORLD : pinocchio::Convention::LOCAL;
  const double t0 = now_s();
  for (size_t k = 0; k < nstates; ++k) {
    const Eigen::Map<const Eigen::VectorXd> qv(qs + k * nq, nq);
    pinocchio::crba(model, data, qv, conv);
    store_symmetric(data.M, nv, M + k * nv * nv);
  }
  const double t1 = now_s();
  *sink += M[(nstates - 1) * nv * nv + 1];
  return t1 - t0;
}

double pinb_time_rnea(void* h, const double* qs, const double* vs, const double* as, size_t nstates,
                      size_t iters, double* sink) {
  auto* pb = static_cast<PinBench*>(h);
  const pinocchio::Model& model = pb->model;
  pinocchio::Data& data = *pb->data;
  const int nq = model.nq, nv = model.nv;
  double s = 0.0;
  size_t k = 0;
  const double t0 = now_s();
  for (size_t i = 0; i < iters; ++i) {
    const Eigen::Map<const Eigen::VectorXd> qv(qs + k * nq, nq), vv(vs + k * nv, nv),
        av(as + k * nv, nv);
    s += pinocchio::rnea(model, data, qv, vv, av)(static_cast<int>(i % nv));
    if (++k == nstates) k = 0;
  }
  const double t1 = now_s();
  *sink += s;
  return t1 - t0;
}

}  // extern "C"
