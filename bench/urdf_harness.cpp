// The C benchmark of a URDF robot (bench/urdf.py): the generated C of each build flavour and
// Pinocchio's rnea / crba / aba / nonLinearEffects / frame Jacobians, in one binary, checked
// against each other at the timed state, then timed interleaved (every repeat runs every case
// once, in a rotated order), every repeat's figure reported.
//
//   urdf_harness INPUT [MODEL] [--repeats R] [--target-ms T] [--only SUBSTRING]
//
// INPUT (written by bench/urdf.py): "urdf-bench-input 1 NQ NV NP NF", then the NP parameters
// and one state: q (NQ, Pinocchio's convention, which is legdyn's), v (NV), a (NV), tau (NV).
// MODEL: the Pinocchio model (see urdf_pinocchio.cpp); without it, or when built with
// LEGDYN_NO_PINOCCHIO, only the generated side is timed. One JSON object on stdout; when a
// flavour disagrees with Pinocchio (or with the portable flavour) beyond 1e-10 relative, the
// check is printed with "check_failed": true and the exit status is 3, nothing timed.
//
// A model built with derivatives (urdf_the_derivatives not NULL) has them checked too (1e-9
// relative, each matrix) and timed; against computeRNEADerivatives and computeABADerivatives
// when the harness is compiled with -DURDF_DERIVATIVES (and linked with
// urdf_pinocchio_derivatives.cpp instead of urdf_pinocchio.cpp).
// --only SUBSTRING: time only the cases whose name holds it (every check still runs).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "urdf_api.h"
#include "urdf_derivatives_api.h"

namespace {

constexpr double TOLERANCE = 1e-10;  // relative: max |diff| / max |value|
constexpr double TOLERANCE_DERIVATIVES = 1e-9;  // the same, each derivative matrix

double now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

struct Input {
  int nq = 0, nv = 0, np = 0, nf = 0;
  std::vector<double> p, q, v, a, tau;
};

bool read_input(const char* path, Input& in) {
  FILE* f = std::fopen(path, "r");
  if (!f) return false;
  char magic[64] = {0};
  int version = 0;
  bool ok =
      std::fscanf(f, "%63s %d %d %d %d %d", magic, &version, &in.nq, &in.nv, &in.np, &in.nf) == 6 &&
      std::strcmp(magic, "urdf-bench-input") == 0 && version == 1;
  auto read = [&](std::vector<double>& dst, int n) {
    for (int i = 0; i < n && ok; ++i) {
      double x;
      ok = std::fscanf(f, "%lf", &x) == 1;
      dst.push_back(x);
    }
  };
  read(in.p, in.np);
  read(in.q, in.nq);
  read(in.v, in.nv);
  read(in.a, in.nv);
  read(in.tau, in.nv);
  std::fclose(f);
  return ok;
}

struct Case {
  std::string name;
  std::function<double(size_t)> run;  // seconds for `iters` calls
};

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

struct MaxDiff {
  double abs = 0.0, scale = 0.0;
  bool done = false;
  void add(const std::vector<double>& x, const std::vector<double>& y) {
    done = true;
    for (size_t i = 0; i < x.size(); ++i) {
      abs = std::max(abs, std::fabs(x[i] - y[i]));
      scale = std::max(scale, std::fabs(y[i]));
    }
  }
  double rel() const { return scale > 0 ? abs / scale : abs; }
};

void print_array(const char* name, const std::vector<double>& x, bool comma) {
  std::printf("    \"%s\": [", name);
  for (size_t i = 0; i < x.size(); ++i) std::printf("%s%.17g", i ? ", " : "", x[i]);
  std::printf("]%s\n", comma ? "," : "");
}

// The five functions of one flavour at the state (and the derivatives, when it has them).
struct Outputs {
  std::vector<double> M, tau, ddq, nle, J;
  std::vector<double> dtau_dq, dtau_dv, da_dq, da_dv, da_dtau;
  int status = 0;
};

// flavour k's derivatives, or NULL
const urdf_derivative_flavour* derivatives_of(int k) {
  return urdf_the_derivatives ? &urdf_the_derivatives[k] : nullptr;
}

Outputs evaluate(const urdf_flavour& f, const urdf_derivative_flavour* df, const Input& in) {
  Outputs o;
  o.M.assign(static_cast<size_t>(in.nv) * in.nv, 0.0);
  o.tau.assign(in.nv, 0.0);
  o.ddq.assign(in.nv, 0.0);
  o.nle.assign(in.nv, 0.0);
  o.J.assign(static_cast<size_t>(in.nf) * 6 * in.nv, 0.0);
  const double* p = in.p.data();
  o.status |= f.mass_matrix(in.q.data(), p, o.M.data());
  o.status |= f.inverse_dynamics(in.q.data(), in.v.data(), in.a.data(), p, o.tau.data());
  o.status |= f.forward_dynamics(in.q.data(), in.v.data(), in.tau.data(), p, o.ddq.data());
  o.status |= f.nonlinear_effects(in.q.data(), in.v.data(), p, o.nle.data());
  o.status |= f.frame_jacobians(in.q.data(), o.J.data());
  if (df) {
    const size_t n2 = static_cast<size_t>(in.nv) * in.nv;
    for (auto* m : {&o.dtau_dq, &o.dtau_dv, &o.da_dq, &o.da_dv, &o.da_dtau}) m->assign(n2, 0.0);
    o.status |= df->inverse_dynamics_derivatives(in.q.data(), in.v.data(), in.a.data(), p,
                                                 o.dtau_dq.data(), o.dtau_dv.data());
    o.status |= df->forward_dynamics_derivatives(
        in.q.data(), in.v.data(), in.tau.data(), p, o.da_dq.data(), o.da_dv.data(),
        o.da_dtau.data());
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const char* input_path = nullptr;
  const char* model_path = nullptr;
  int repeats = 101;
  double target_ms = 2.0;
  const char* only = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--target-ms") && i + 1 < argc) {
      target_ms = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
    } else if (!input_path) {
      input_path = argv[i];
    } else {
      model_path = argv[i];
    }
  }
  const urdf_robot& R = urdf_the_robot;
  Input in;
  if (!input_path || !read_input(input_path, in)) {
    std::fprintf(stderr, "urdf_harness: cannot read the input %s\n", input_path ? input_path : "");
    return 2;
  }
  if (in.nq != R.nq || in.nv != R.nv || in.np != R.np || in.nf != R.nf) {
    std::fprintf(stderr, "urdf_harness: input sizes (%d %d %d %d) are not %s's (%d %d %d %d)\n",
                 in.nq, in.nv, in.np, in.nf, R.robot, R.nq, R.nv, R.np, R.nf);
    return 2;
  }
  void* pin = nullptr;
#ifndef LEGDYN_NO_PINOCCHIO
  if (model_path) {
    char err[512] = {0};
    pin = upb_load(model_path, err, sizeof err);
    if (!pin) {
      std::fprintf(stderr, "urdf_harness: %s\n", err);
      return 2;
    }
    if (upb_nq(pin) != R.nq || upb_nv(pin) != R.nv || upb_nframes(pin) != R.nf) {
      std::fprintf(stderr, "urdf_harness: the Pinocchio model's sizes are not %s's\n", R.robot);
      return 2;
    }
  }
#else
  (void)model_path;
#endif
  const int nv = R.nv, nf = R.nf;

  // ---- the checks, at the timed state ----
  std::vector<Outputs> outs;
  for (int k = 0; k < R.nflavours; ++k) outs.push_back(evaluate(R.flavours[k], derivatives_of(k), in));
  Outputs ref;  // Pinocchio's
  std::vector<double> M_world(static_cast<size_t>(nv) * nv), ddq_world(nv);
#ifndef LEGDYN_NO_PINOCCHIO
  if (pin) {
    ref = Outputs();
    ref.M.assign(static_cast<size_t>(nv) * nv, 0.0);
    ref.tau.assign(nv, 0.0);
    ref.ddq.assign(nv, 0.0);
    ref.nle.assign(nv, 0.0);
    ref.J.assign(static_cast<size_t>(nf) * 6 * nv, 0.0);
    upb_crba(pin, in.q.data(), 0, ref.M.data());
    upb_crba(pin, in.q.data(), 1, M_world.data());
    upb_rnea(pin, in.q.data(), in.v.data(), in.a.data(), ref.tau.data());
    upb_aba(pin, in.q.data(), in.v.data(), in.tau.data(), 0, ref.ddq.data());
    upb_aba(pin, in.q.data(), in.v.data(), in.tau.data(), 1, ddq_world.data());
    upb_nle(pin, in.q.data(), in.v.data(), ref.nle.data());
    upb_frame_jacobians(pin, in.q.data(), ref.J.data());
#ifdef URDF_DERIVATIVES
    const size_t n2 = static_cast<size_t>(nv) * nv;
    for (auto* m : {&ref.dtau_dq, &ref.dtau_dv, &ref.da_dq, &ref.da_dv, &ref.da_dtau})
      m->assign(n2, 0.0);
    upb_rnea_derivatives(pin, in.q.data(), in.v.data(), in.a.data(), ref.dtau_dq.data(),
                         ref.dtau_dv.data());
    upb_aba_derivatives(pin, in.q.data(), in.v.data(), in.tau.data(), ref.da_dq.data(),
                        ref.da_dv.data(), ref.da_dtau.data());
#endif
  }
#endif
  const bool derivatives = urdf_the_derivatives != nullptr;
  // adam's M and h at the state (H from q: the normalised quaternion and the position)
  const urdf_adam* adam = urdf_the_adam;
  std::vector<double> H(16, 0.0), M_adam(static_cast<size_t>(nv) * nv), h_adam(nv);
  int adam_status = 0;
  if (adam) {
    const double* qq = in.q.data();
    const double n = std::sqrt(qq[3] * qq[3] + qq[4] * qq[4] + qq[5] * qq[5] + qq[6] * qq[6]);
    const double x = qq[3] / n, y = qq[4] / n, z = qq[5] / n, w = qq[6] / n;
    const double Rm[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                             {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                             {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) H[j * 4 + i] = Rm[i][j];  // column-major
      H[12 + i] = qq[i];
    }
    H[15] = 1.0;
    std::vector<double> Mc(M_adam.size());
    adam_status |= adam->mass_matrix(H.data(), qq + 7, Mc.data());
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j < nv; ++j) M_adam[i * nv + j] = Mc[j * nv + i];  // to row-major
    adam_status |= adam->bias_force(H.data(), qq + 7, in.v.data(), in.v.data() + 6, h_adam.data());
  }
  const char* algs[] = {"crba", "crba_world", "rnea", "aba", "aba_world", "nle", "frame_jacobians"};
  bool failed = false;
  std::printf("{\n  \"robot\": \"%s\",\n", R.robot);
  std::printf("  \"pinocchio\": %s%s%s,\n", pin ? "\"" : "",
#ifndef LEGDYN_NO_PINOCCHIO
              pin ? upb_version() : "null",
#else
              "null",
#endif
              pin ? "\"" : "");
  std::printf("  \"compiler\": \"g++ %s\",\n", __VERSION__);
  std::printf("  \"tolerance\": %g,\n  \"tolerance_derivatives\": %g,\n",
              TOLERANCE, TOLERANCE_DERIVATIVES);
  std::printf("  \"derivatives_vs_pinocchio\": %s,\n",
              derivatives && pin && !ref.dtau_dq.empty() ? "true" : "false");
  std::printf("  \"check\": {\n");
  for (int k = 0; k < R.nflavours; ++k) {
    const Outputs& o = outs[static_cast<size_t>(k)];
    failed |= o.status != 0;
    std::printf("    \"%s\": {\"status\": %d", R.flavours[k].name, o.status);
    // against Pinocchio, and (k > 0) against the portable flavour
    for (int against = 0; against < 2; ++against) {
      if (against == 0 && !pin) continue;
      if (against == 1 && k == 0) continue;
      const Outputs& r = against == 0 ? ref : outs[0];
      const std::vector<double>* mine[] = {&o.M, &o.M, &o.tau, &o.ddq, &o.ddq, &o.nle, &o.J};
      const std::vector<double>* theirs[] = {&r.M,   against ? &r.M : &M_world,     &r.tau,
                                             &r.ddq, against ? &r.ddq : &ddq_world, &r.nle,
                                             &r.J};
      for (int j = 0; j < 7; ++j) {
        if (against == 1 && (j == 1 || j == 4)) continue;
        MaxDiff d;
        d.add(*mine[j], *theirs[j]);
        failed |= !(d.rel() <= TOLERANCE);
        std::printf(
            ",\n      \"%s_vs_%s\": {\"max_abs\": %.6g, \"max_value\": %.6g, "
            "\"max_rel\": %.6g}",
            algs[j], against ? "portable" : "pinocchio", d.abs, d.scale, d.rel());
      }
      // the derivatives: every matrix against Pinocchio's (when linked) or the portable one's
      if (!derivatives || (against == 0 && r.dtau_dq.empty())) continue;
      const char* dnames[] = {"dtau_dq", "dtau_dv", "da_dq", "da_dv", "da_dtau"};
      const std::vector<double>* dmine[] = {&o.dtau_dq, &o.dtau_dv, &o.da_dq, &o.da_dv,
                                            &o.da_dtau};
      const std::vector<double>* dtheirs[] = {&r.dtau_dq, &r.dtau_dv, &r.da_dq, &r.da_dv,
                                              &r.da_dtau};
      for (int j = 0; j < 5; ++j) {
        MaxDiff d;
        d.add(*dmine[j], *dtheirs[j]);
        failed |= !(d.rel() <= TOLERANCE_DERIVATIVES);
        std::printf(
            ",\n      \"%s_vs_%s\": {\"max_abs\": %.6g, \"max_value\": %.6g, "
            "\"max_rel\": %.6g}",
            dnames[j], against ? "portable" : "pinocchio", d.abs, d.scale, d.rel());
      }
    }
    std::printf("}%s\n", k + 1 < R.nflavours ? "," : "");
  }
  if (adam) {
    MaxDiff dm, dh;
    dm.add(M_adam, outs[0].M);
    dh.add(h_adam, outs[0].nle);
    failed |= adam_status != 0 || !(dm.rel() <= TOLERANCE) || !(dh.rel() <= TOLERANCE);
    std::printf(
        ",\n  \"adam\": {\"status\": %d, \"M_vs_portable\": {\"max_abs\": %.6g, "
        "\"max_rel\": %.6g}, \"h_vs_portable_nle\": {\"max_abs\": %.6g, "
        "\"max_rel\": %.6g}}",
        adam_status, dm.abs, dm.rel(), dh.abs, dh.rel());
  }
  std::printf("  },\n  \"outputs\": {\n");
  print_array("M", outs[0].M, true);
  print_array("tau", outs[0].tau, true);
  print_array("ddq", outs[0].ddq, true);
  print_array("nle", outs[0].nle, true);
  print_array("J", outs[0].J, derivatives);
  if (derivatives) {
    print_array("dtau_dq", outs[0].dtau_dq, true);
    print_array("dtau_dv", outs[0].dtau_dv, true);
    print_array("da_dq", outs[0].da_dq, true);
    print_array("da_dv", outs[0].da_dv, true);
    print_array("da_dtau", outs[0].da_dtau, false);
  }
  std::printf("  },\n  \"check_failed\": %s", failed ? "true" : "false");
  if (failed) {
    std::printf("\n}\n");
    std::fprintf(stderr, "urdf_harness: %s: the sides disagree beyond %g relative: nothing timed\n",
                 R.robot, TOLERANCE);
    return 3;
  }

  // ---- the cases ----
  double sink = 0.0;
  const double *q = in.q.data(), *v = in.v.data(), *a = in.a.data(), *tau = in.tau.data(),
               *p = in.p.data();
  std::vector<double> out(static_cast<size_t>(std::max(3 * nv * nv, nf * 6 * nv)) + 1);
  std::vector<double> s_(static_cast<size_t>(R.ntrig) + 1), c_(static_cast<size_t>(R.ntrig) + 1);
  std::vector<Case> cases;
  // one generated function: `call` runs it once into out, `n` outputs
  auto gen_case = [&](const std::string& name, std::function<int()> call, size_t n) {
    cases.push_back({name, [&, call, n](size_t iters) {
                       double s = 0.0;
                       int st = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         st |= call();
                         s += out[i % n];
                       }
                       const double t1 = now_s();
                       sink += s + st;
                       return t1 - t0;
                     }});
  };
  double* o = out.data();
  for (int k = 0; k < R.nflavours; ++k) {
    const urdf_flavour f = R.flavours[k];
    const std::string fl = f.name;
    gen_case(fl + "_rnea", [=] { return f.inverse_dynamics(q, v, a, p, o); }, nv);
#ifndef LEGDYN_NO_PINOCCHIO
    if (pin && k == 0)
      cases.push_back({"pin_rnea", [&](size_t it) {
                         return upb_time(pin, UPB_RNEA, q, v, a, tau, it, &sink);
                       }});
#endif
    gen_case(fl + "_crba", [=] { return f.mass_matrix(q, p, o); }, static_cast<size_t>(nv) * nv);
#ifndef LEGDYN_NO_PINOCCHIO
    if (pin && k == 0) {
      for (int w : {UPB_CRBA_LOCAL, UPB_CRBA_WORLD, UPB_CRBA_LOCAL_SYMMETRISED}) {
        const char* nm = w == UPB_CRBA_LOCAL   ? "pin_crba_local"
                         : w == UPB_CRBA_WORLD ? "pin_crba_world"
                                               : "pin_crba_local_symmetrised";
        cases.push_back(
            {nm, [&, w](size_t it) { return upb_time(pin, w, q, v, a, tau, it, &sink); }});
      }
    }
#endif
    gen_case(fl + "_aba", [=] { return f.forward_dynamics(q, v, tau, p, o); }, nv);
#ifndef LEGDYN_NO_PINOCCHIO
    if (pin && k == 0) {
      for (int w : {UPB_ABA_LOCAL, UPB_ABA_WORLD}) {
        const char* nm = w == UPB_ABA_LOCAL ? "pin_aba_local" : "pin_aba_world";
        cases.push_back(
            {nm, [&, w](size_t it) { return upb_time(pin, w, q, v, a, tau, it, &sink); }});
      }
    }
#endif
    gen_case(
        fl + "_frame_jacobians", [=] { return f.frame_jacobians(q, o); },
        static_cast<size_t>(nf) * 6 * nv);
#ifndef LEGDYN_NO_PINOCCHIO
    if (pin && k == 0)
      cases.push_back({"pin_frame_jacobians", [&](size_t it) {
                         return upb_time(pin, UPB_FRAME_JACOBIANS, q, v, a, tau, it, &sink);
                       }});
#endif
    gen_case(fl + "_nle", [=] { return f.nonlinear_effects(q, v, p, o); }, nv);
    if (const urdf_derivative_flavour* df = derivatives_of(k)) {
      const size_t n2 = static_cast<size_t>(nv) * nv;
      double *o1 = o + n2, *o2 = o + 2 * n2;
      gen_case(
          fl + "_rnea_derivatives",
          [=] { return df->inverse_dynamics_derivatives(q, v, a, p, o, o1); }, 2 * n2);
      gen_case(
          fl + "_aba_derivatives",
          [=] { return df->forward_dynamics_derivatives(q, v, tau, p, o, o1, o2); }, 3 * n2);
#if !defined(LEGDYN_NO_PINOCCHIO) && defined(URDF_DERIVATIVES)
      if (pin && k == 0) {
        for (int w : {0, 1})
          cases.push_back({w == 0 ? "pin_rnea_derivatives" : "pin_aba_derivatives",
                           [&, w](size_t it) {
                             return upb_time_derivatives(pin, w, q, v, a, tau, it, &sink);
                           }});
      }
#endif
    }
#ifndef LEGDYN_NO_PINOCCHIO
    if (pin && k == 0)
      cases.push_back(
          {"pin_nle", [&](size_t it) { return upb_time(pin, UPB_NLE, q, v, a, tau, it, &sink); }});
#endif
    if (f.sincos) {
      cases.push_back({"limit_sincos_" + fl, [&, f](size_t iters) {
                         double s = 0.0;
                         const double t0 = now_s();
                         for (size_t i = 0; i < iters; ++i) {
                           f.sincos(q, s_.data(), c_.data());
                           s += s_[i % R.ntrig] + c_[i % R.ntrig];
                         }
                         const double t1 = now_s();
                         sink += s;
                         return t1 - t0;
                       }});
    }
  }
  if (adam) {
    cases.push_back({"adam_crba", [&, adam](size_t iters) {
                       double s = 0.0;
                       int st = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         st |= adam->mass_matrix(H.data(), q + 7, out.data());
                         s += out[i % (static_cast<size_t>(nv) * nv)];
                       }
                       const double t1 = now_s();
                       sink += s + st;
                       return t1 - t0;
                     }});
    cases.push_back({"adam_nle", [&, adam](size_t iters) {
                       double s = 0.0;
                       int st = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         st |= adam->bias_force(H.data(), q + 7, v, v + 6, out.data());
                         s += out[i % static_cast<size_t>(nv)];
                       }
                       const double t1 = now_s();
                       sink += s + st;
                       return t1 - t0;
                     }});
  }
  // stores of every output, and of the nonzero ones only (M and J have structural zeros,
  // which generated code may store wider than one a store)
  auto nonzeros = [](const std::vector<double>& x) {
    size_t n = 0;
    for (double e : x) n += e != 0.0;
    return std::max<size_t>(n, 1);
  };
  const std::pair<const char*, size_t> stores[] = {
      {"limit_store_M", static_cast<size_t>(nv) * nv},
      {"limit_store_v", static_cast<size_t>(nv)},
      {"limit_store_J", static_cast<size_t>(nf) * 6 * nv},
      {"limit_store_M_nonzero", nonzeros(outs[0].M)},
      {"limit_store_J_nonzero", nonzeros(outs[0].J)}};
  std::printf(",\n  \"nonzeros\": {\"M\": %zu, \"J\": %zu}", nonzeros(outs[0].M),
              nonzeros(outs[0].J));
  for (const auto& st : stores) {
    const size_t n = st.second;
    cases.push_back({st.first, [&, n](size_t iters) {
                       double s = 0.0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         urdf_limit_store(n, q[i % R.nq], out.data());
                         s += out[i % n];
                       }
                       const double t1 = now_s();
                       sink += s;
                       return t1 - t0;
                     }});
  }

  if (only) {
    std::vector<Case> kept;
    for (auto& c : cases)
      if (c.name.find(only) != std::string::npos) kept.push_back(c);
    cases = kept;
  }
  // Calibrate: calls for about target_ms a measurement (at least one).
  std::vector<size_t> iters(cases.size());
  for (size_t c = 0; c < cases.size(); ++c) {
    cases[c].run(1);  // warm up
    size_t n = 1;
    double t = cases[c].run(n);
    while (t < 1e-3 * target_ms / 8 && n < (size_t{1} << 40)) {
      n *= 4;
      t = cases[c].run(n);
    }
    iters[c] = std::max<size_t>(1, static_cast<size_t>(n * (1e-3 * target_ms) / std::max(t, 1e-9)));
  }
  std::vector<std::vector<double>> ns(cases.size());
  for (int r = 0; r < repeats; ++r) {
    for (size_t j = 0; j < cases.size(); ++j) {
      const size_t c = (j + static_cast<size_t>(r)) % cases.size();
      const double t = cases[c].run(iters[c]);
      ns[c].push_back(1e9 * t / static_cast<double>(iters[c]));
    }
  }
  std::printf(",\n  \"repeats\": %d,\n  \"target_ms\": %g,\n  \"cases\": {\n", repeats, target_ms);
  for (size_t c = 0; c < cases.size(); ++c) {
    std::printf("    \"%s\": {\"median_ns\": %.6g, \"min_ns\": %.6g, \"iters\": %zu, \"ns\": [",
                cases[c].name.c_str(), median(ns[c]), *std::min_element(ns[c].begin(), ns[c].end()),
                iters[c]);
    for (size_t r = 0; r < ns[c].size(); ++r) std::printf("%s%.6g", r ? ", " : "", ns[c][r]);
    std::printf("]}%s\n", c + 1 < cases.size() ? "," : "");
  }
  std::printf("  },\n  \"sink\": %.17g\n}\n", std::isfinite(sink) ? sink : 0.0);
  for (size_t c = 0; c < cases.size(); ++c) {
    std::fprintf(stderr, "urdf_harness: %s %-28s median %10.1f ns  min %10.1f ns  (%zu x %d)\n",
                 R.robot, cases[c].name.c_str(), median(ns[c]),
                 *std::min_element(ns[c].begin(), ns[c].end()), iters[c], repeats);
  }
#ifndef LEGDYN_NO_PINOCCHIO
  if (pin) upb_free(pin);
#endif
  return 0;
}
