// The Pinocchio anchor of the URDF-robot benchmark (bench/urdf.py): rnea, crba, aba,
// nonLinearEffects and the frame Jacobians of any kinematic tree, timed in C++.
//
// As bench/pinocchio_harness.cpp: header-only Pinocchio from the pin wheel (Eigen from the casadi
// wheel), nothing of libpinocchio linked, compiled -O3 -march=native like the generated C. The
// URDF parser lives in the wheel's compiled libraries, so bench/urdf.py loads the URDF with
// Pinocchio in Python and writes the model out as text, which upb_load rebuilds:
//
//   urdf-pinocchio-model 1
//   njoints N
//   joint NAME TYPE PARENT R(9, row-major) t(3) mass lever(3) inertia(9) [axis(3)]
//   ...                                  (axis only for JointModelRevoluteUnaligned)
//   nframes K
//   frame NAME PARENT_JOINT R(9) t(3)    (the benchmarked frames, FRAME_NAMES' order)
//
// The inertias are Pinocchio's own after it merged the fixed joints, so the tree here is the
// tree Pinocchio built from the URDF. This object does not depend on the generated C: it is
// compiled once (a minute or two) and cached by bench/cbuild.py's cache.

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "pinocchio/multibody.hpp"
#include "pinocchio/algorithm/aba.hpp"
#include "pinocchio/algorithm/crba.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/jacobian.hpp"
#include "pinocchio/algorithm/rnea.hpp"

#include "urdf_api.h"

namespace {

struct Upb {
  pinocchio::Model model;
  pinocchio::Data* data = nullptr;
  std::vector<pinocchio::FrameIndex> frames;
  std::vector<pinocchio::Data::Matrix6x> J;  // one per frame, zero outside its chain
};

double now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

void store_full(const Eigen::MatrixXd& M, int nv, double* out) {
  // data.M holds the upper triangle (col-major); out is the full matrix, row-major.
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j < nv; ++j) out[i * nv + j] = i <= j ? M(i, j) : M(j, i);
}

bool read_placement(std::istream& in, pinocchio::SE3& M) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) in >> R(i, j);
  for (int i = 0; i < 3; ++i) in >> t(i);
  M = pinocchio::SE3(R, t);
  return static_cast<bool>(in);
}

pinocchio::JointIndex add_joint(Upb& u, const std::string& type, pinocchio::JointIndex parent,
                                const pinocchio::SE3& M, const std::string& name,
                                const Eigen::Vector3d& axis, bool& ok) {
  using namespace pinocchio;
  ok = true;
  if (type == "JointModelFreeFlyer")
    return u.model.addJoint(parent, JointModelFreeFlyer(), M, name);
  if (type == "JointModelRX") return u.model.addJoint(parent, JointModelRX(), M, name);
  if (type == "JointModelRY") return u.model.addJoint(parent, JointModelRY(), M, name);
  if (type == "JointModelRZ") return u.model.addJoint(parent, JointModelRZ(), M, name);
  if (type == "JointModelPX") return u.model.addJoint(parent, JointModelPX(), M, name);
  if (type == "JointModelPY") return u.model.addJoint(parent, JointModelPY(), M, name);
  if (type == "JointModelPZ") return u.model.addJoint(parent, JointModelPZ(), M, name);
  if (type == "JointModelRevoluteUnaligned")
    return u.model.addJoint(parent, JointModelRevoluteUnaligned(axis), M, name);
  ok = false;
  return 0;
}

}  // namespace

extern "C" {

const char* upb_version(void) { return PINOCCHIO_VERSION; }

void* upb_load(const char* path, char* err, size_t errlen) {
  std::ifstream in(path);
  if (!in) {
    std::snprintf(err, errlen, "cannot open %s", path);
    return nullptr;
  }
  std::string magic, word;
  int version = 0, n = 0;
  in >> magic >> version >> word >> n;
  if (magic != "urdf-pinocchio-model" || version != 1 || word != "njoints" || n <= 0) {
    std::snprintf(err, errlen, "%s: not a urdf-pinocchio-model 1 file", path);
    return nullptr;
  }
  auto* u = new Upb();
  auto fail = [&](const std::string& what) {
    std::snprintf(err, errlen, "%s: %s", path, what.c_str());
    delete u;
    return nullptr;
  };
  for (int k = 0; k < n; ++k) {
    std::string tag, name, type;
    long parent = -1;
    in >> tag >> name >> type >> parent;
    pinocchio::SE3 M;
    if (tag != "joint" || !in || !read_placement(in, M)) return fail("joint line unreadable");
    double mass = 0.0;
    Eigen::Vector3d c, axis = Eigen::Vector3d::UnitZ();
    Eigen::Matrix3d I;
    in >> mass;
    for (int i = 0; i < 3; ++i) in >> c(i);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) in >> I(i, j);
    if (type == "JointModelRevoluteUnaligned")
      for (int i = 0; i < 3; ++i) in >> axis(i);
    if (!in) return fail("joint " + name + ": numbers unreadable");
    bool ok = false;
    const auto id =
        add_joint(*u, type, static_cast<pinocchio::JointIndex>(parent), M, name, axis, ok);
    if (!ok) return fail("joint " + name + ": type " + type + " not supported");
    u->model.appendBodyToJoint(id, pinocchio::Inertia(mass, c, pinocchio::Symmetric3(I)),
                               pinocchio::SE3::Identity());
  }
  int nf = -1;
  in >> word >> nf;
  if (word != "nframes" || nf < 0) return fail("no nframes line");
  for (int k = 0; k < nf; ++k) {
    std::string tag, name;
    long joint = -1;
    in >> tag >> name >> joint;
    pinocchio::SE3 M;
    if (tag != "frame" || !in || !read_placement(in, M)) return fail("frame line unreadable");
    u->frames.push_back(u->model.addFrame(pinocchio::Frame(
        name, static_cast<pinocchio::JointIndex>(joint), M, pinocchio::FrameType::OP_FRAME)));
  }
  u->data = new pinocchio::Data(u->model);
  u->J.assign(u->frames.size(), pinocchio::Data::Matrix6x::Zero(6, u->model.nv));
  return u;
}

void upb_free(void* h) {
  auto* u = static_cast<Upb*>(h);
  if (u) {
    delete u->data;
    delete u;
  }
}

int upb_nq(void* h) { return static_cast<Upb*>(h)->model.nq; }
int upb_nv(void* h) { return static_cast<Upb*>(h)->model.nv; }
int upb_nframes(void* h) { return static_cast<int>(static_cast<Upb*>(h)->frames.size()); }

void upb_crba(void* h, const double* q, int world, double* M) {
  auto* u = static_cast<Upb*>(h);
  const Eigen::Map<const Eigen::VectorXd> qv(q, u->model.nq);
  pinocchio::crba(u->model, *u->data, qv,
                  world ? pinocchio::Convention::WORLD : pinocchio::Convention::LOCAL);
  store_full(u->data->M, u->model.nv, M);
}

void upb_rnea(void* h, const double* q, const double* v, const double* a, double* tau) {
  auto* u = static_cast<Upb*>(h);
  const int nq = u->model.nq, nv = u->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), av(a, nv);
  const Eigen::VectorXd& t = pinocchio::rnea(u->model, *u->data, qv, vv, av);
  for (int i = 0; i < nv; ++i) tau[i] = t(i);
}

void upb_aba(void* h, const double* q, const double* v, const double* tau, int world, double* a) {
  auto* u = static_cast<Upb*>(h);
  const int nq = u->model.nq, nv = u->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), tv(tau, nv);
  const Eigen::VectorXd& dd =
      pinocchio::aba(u->model, *u->data, qv, vv, tv,
                     world ? pinocchio::Convention::WORLD : pinocchio::Convention::LOCAL);
  for (int i = 0; i < nv; ++i) a[i] = dd(i);
}

void upb_nle(void* h, const double* q, const double* v, double* nle) {
  auto* u = static_cast<Upb*>(h);
  const int nq = u->model.nq, nv = u->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv);
  const Eigen::VectorXd& b = pinocchio::nonLinearEffects(u->model, *u->data, qv, vv);
  for (int i = 0; i < nv; ++i) nle[i] = b(i);
}

void upb_frame_jacobians(void* h, const double* q, double* J) {
  auto* u = static_cast<Upb*>(h);
  const int nv = u->model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, u->model.nq);
  pinocchio::computeJointJacobians(u->model, *u->data, qv);
  for (size_t f = 0; f < u->frames.size(); ++f) {
    pinocchio::getFrameJacobian(u->model, *u->data, u->frames[f], pinocchio::LOCAL_WORLD_ALIGNED,
                                u->J[f]);
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < nv; ++c) J[(f * 6 + r) * nv + c] = u->J[f](r, c);
  }
}

double upb_time(void* h, int which, const double* q, const double* v, const double* a,
                const double* tau, size_t iters, double* sink) {
  auto* u = static_cast<Upb*>(h);
  const pinocchio::Model& model = u->model;
  pinocchio::Data& data = *u->data;
  const int nq = model.nq, nv = model.nv;
  const Eigen::Map<const Eigen::VectorXd> qv(q, nq), vv(v, nv), av(a, nv), tv(tau, nv);
  using pinocchio::Convention;
  double s = 0.0;
  const double t0 = now_s();
  switch (which) {
    case UPB_CRBA_LOCAL:
    case UPB_CRBA_WORLD: {
      const auto conv = which == UPB_CRBA_WORLD ? Convention::WORLD : Convention::LOCAL;
      for (size_t i = 0; i < iters; ++i) {
        pinocchio::crba(model, data, qv, conv);
        s += data.M(0, static_cast<int>(i % nv));
      }
      break;
    }
    case UPB_CRBA_LOCAL_SYMMETRISED:
      for (size_t i = 0; i < iters; ++i) {
        pinocchio::crba(model, data, qv, Convention::LOCAL);
        data.M.triangularView<Eigen::StrictlyLower>() =
            data.M.transpose().triangularView<Eigen::StrictlyLower>();
        s += data.M(static_cast<int>(i % nv), 0);
      }
      break;
    case UPB_RNEA:
      for (size_t i = 0; i < iters; ++i)
        s += pinocchio::rnea(model, data, qv, vv, av)(static_cast<int>(i % nv));
      break;
    case UPB_ABA_LOCAL:
    case UPB_ABA_WORLD: {
      const auto conv = which == UPB_ABA_WORLD ? Convention::WORLD : Convention::LOCAL;
      for (size_t i = 0; i < iters; ++i)
        s += pinocchio::aba(model, data, qv, vv, tv, conv)(static_cast<int>(i % nv));
      break;
    }
    case UPB_FRAME_JACOBIANS:
      for (size_t i = 0; i < iters; ++i) {
        pinocchio::computeJointJacobians(model, data, qv);
        for (size_t f = 0; f < u->frames.size(); ++f) {
          pinocchio::getFrameJacobian(model, data, u->frames[f], pinocchio::LOCAL_WORLD_ALIGNED,
                                      u->J[f]);
        }
        s += u->J.empty() ? 0.0 : u->J[i % u->J.size()](0, static_cast<int>(i % nv));
      }
      break;
    case UPB_NLE:
      for (size_t i = 0; i < iters; ++i)
        s += pinocchio::nonLinearEffects(model, data, qv, vv)(static_cast<int>(i % nv));
      break;
    default:
      return -1.0;
  }
  const double t1 = now_s();
  *sink += s;
  return t1 - t0;
}

}  // extern "C"
