// The C benchmark harness of bench/run.py: the generated portable C99 quadruped functions
// and Pinocchio's crba / rnea, in one binary, checked against each other, then timed
// interleaved (every repeat runs every case once, in a rotated order), medians reported.
//
//   harness INPUT [MODEL] [--repeats R] [--target-ms T]
//
// INPUT (written by run.py): "legdyn-bench-input 1 S NP NQ NQP NV", the NP parameters, then S
// states, each q (NQ, ours: ZYX Euler base), q (NQP, Pinocchio: quaternion base), v (NV), vdot
// (NV). MODEL: the Pinocchio joint tree (see pinocchio_harness.cpp); without it, or when built
// with LEGDYN_NO_PINOCCHIO, only the generated side is timed. One JSON object on stdout; a
// disagreement of M (or tau) beyond 1e-9 relative prints it with "check_failed" and exits 3.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bench_api.h"

extern "C" {
// The generated functions (generated/c/quadruped.h, less `restrict`; bench_kernels.c checks them).
int quadruped_mass_matrix(const double* q, const double* p, double* M);
int quadruped_mass_matrix_batch(size_t n, const double* q, size_t q_stride, const double* p,
                                size_t p_stride, double* M);
int quadruped_inverse_dynamics(const double* q, const double* v, const double* vdot,
                               const double* p, double* tau);
}

namespace {

constexpr int NV = 22, NQ = 22, NM = NV * NV;
constexpr double TOLERANCE = 1e-9;  // relative: max |diff| / max |value|

double now_s() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

struct Input {
  int S = 0, NP = 0, NQP = 0;
  std::vector<double> p, q, qp, v, a;  // S rows each
};

bool read_input(const char* path, Input& in) {
  FILE* f = std::fopen(path, "r");
  if (!f) return false;
  char magic[64] = {0};
  int version = 0, nq = 0, nv = 0;
  bool ok = std::fscanf(f, "%63s %d %d %d %d %d %d", magic, &version, &in.S, &in.NP, &nq, &in.NQP,
                        &nv) == 7 &&
            std::strcmp(magic, "legdyn-bench-input") == 0 && version == 1 && nq == NQ && nv == NV &&
            in.S > 0;
  auto read = [&](std::vector<double>& dst, size_t n) {
    for (size_t i = 0; i < n && ok; ++i) {
      double x;
      ok = std::fscanf(f, "%lf", &x) == 1;
      dst.push_back(x);
    }
  };
  read(in.p, in.NP);
  for (int s = 0; s < in.S && ok; ++s) {
    read(in.q, NQ);
    read(in.qp, in.NQP);
    read(in.v, NV);
    read(in.a, NV);
  }
  std::fclose(f);
  return ok;
}

struct Case {
  std::string name;
  double per_iter;                    // states per iteration
  std::function<double(size_t)> run;  // seconds for `iters` iterations
};

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  const size_t n = x.size();
  return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

struct MaxDiff {
  double abs = 0.0, scale = 0.0;
  void add(const double* x, const double* y, int n) {
    for (int i = 0; i < n; ++i) {
      abs = std::max(abs, std::fabs(x[i] - y[i]));
      scale = std::max(scale, std::fabs(y[i]));
    }
  }
  double rel() const { return scale > 0 ? abs / scale : abs; }
};

void print_diff(const char* name, const MaxDiff& d, bool comma) {
  std::printf("    \"%s\": {\"max_abs\": %.6g, \"max_value\": %.6g, \"max_rel\": %.6g}%s\n", name,
              d.abs, d.scale, d.rel(), comma ? "," : "");
}

}  // namespace

int main(int argc, char** argv) {
  const char* input_path = nullptr;
  const char* model_path = nullptr;
  int repeats = 15;
  double target_ms = 20.0;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--target-ms") && i + 1 < argc) {
      target_ms = std::atof(argv[++i]);
    } else if (!input_path) {
      input_path = argv[i];
    } else {
      model_path = argv[i];
    }
  }
  Input in;
  if (!input_path || !read_input(input_path, in)) {
    std::fprintf(stderr, "usage: harness INPUT [MODEL] [--repeats R] [--target-ms T]\n");
    return 2;
  }
  const int S = in.S;
  const double* p = in.p.data();

  void* pin = nullptr;
#ifndef LEGDYN_NO_PINOCCHIO
  if (model_path) {
    char err[512] = {0};
    pin = pinb_load(model_path, err, sizeof err);
    if (!pin) {
      std::fprintf(stderr, "harness: %s\n", err);
      return 2;
    }
    if (pinb_nv(pin) != NV || pinb_nq(pin) != in.NQP) {
      std::fprintf(stderr, "harness: model nq %d nv %d, input nq %d nv %d\n", pinb_nq(pin),
                   pinb_nv(pin), in.NQP, NV);
      return 2;
    }
  }
#else
  (void)model_path;
#endif

  // ---- checks: the same computation on both sides, at every state ----
  std::vector<double> M(NM), M2(NM), tau(NV), tau2(NV), batch(static_cast<size_t>(S) * NM);
  MaxDiff d_local, d_world, d_tau, d_batch, d_opt, d_opt_batch, d_opt_soa;
  int status = 0;
  status |= quadruped_mass_matrix_batch(S, in.q.data(), NQ, p, 0, batch.data());
  // The optimised batches: AoS as the portable one; SoA from a transposed copy of the states.
  std::vector<double> opt_batch(batch.size()), soa_q(static_cast<size_t>(S) * NQ),
      soa_M(batch.size());
  for (int s = 0; s < S; ++s) {
    for (int k = 0; k < NQ; ++k) soa_q[static_cast<size_t>(k) * S + s] = in.q[s * NQ + k];
  }
  if (legdyn_opt_mass_matrix_batch) {
    status |= legdyn_opt_mass_matrix_batch(S, in.q.data(), NQ, p, 0, opt_batch.data());
    status |= legdyn_opt_mass_matrix_batch_soa(S, soa_q.data(), S, p, 0, soa_M.data());
    std::vector<double> col(NM);
    for (int s = 0; s < S; ++s) {
      d_opt_batch.add(&opt_batch[static_cast<size_t>(s) * NM], &batch[static_cast<size_t>(s) * NM],
                      NM);
      for (int k = 0; k < NM; ++k) col[k] = soa_M[static_cast<size_t>(k) * S + s];
      d_opt_soa.add(col.data(), &batch[static_cast<size_t>(s) * NM], NM);
    }
  }
  for (int s = 0; s < S; ++s) {
    const double* q = &in.q[s * NQ];
    status |= quadruped_mass_matrix(q, p, M.data());
    d_batch.add(&batch[static_cast<size_t>(s) * NM], M.data(), NM);
    if (legdyn_opt_mass_matrix) {
      status |= legdyn_opt_mass_matrix(q, p, M2.data());
      d_opt.add(M2.data(), M.data(), NM);
    }
    status |= quadruped_inverse_dynamics(q, &in.v[s * NV], &in.a[s * NV], p, tau.data());
#ifndef LEGDYN_NO_PINOCCHIO
    if (pin) {
      const double* qp = &in.qp[s * in.NQP];
      pinb_crba(pin, qp, 0, M2.data());
      d_local.add(M.data(), M2.data(), NM);
      pinb_crba(pin, qp, 1, M2.data());
      d_world.add(M.data(), M2.data(), NM);
      pinb_rnea(pin, qp, &in.v[s * NV], &in.a[s * NV], tau2.data());
      d_tau.add(tau.data(), tau2.data(), NV);
    }
#endif
  }
  bool failed =
      status != 0 || d_batch.rel() > TOLERANCE ||
      (legdyn_opt_mass_matrix && d_opt.rel() > TOLERANCE) ||
      (legdyn_opt_mass_matrix_batch &&
       (d_opt_batch.rel() > TOLERANCE || d_opt_soa.rel() > TOLERANCE)) ||
      (pin && (d_local.rel() > TOLERANCE || d_world.rel() > TOLERANCE || d_tau.rel() > TOLERANCE));
  std::fprintf(stderr,
               "harness: M  ours vs crba: max abs diff %.3g (max |M| %.3g, rel %.3g)%s\n"
               "harness: tau ours vs rnea: max abs diff %.3g (max |tau| %.3g, rel %.3g)\n",
               d_local.abs, d_local.scale, d_local.rel(), pin ? "" : " [no Pinocchio]", d_tau.abs,
               d_tau.scale, d_tau.rel());

  std::printf("{\n  \"states_checked\": %d,\n  \"status\": %d,\n", S, status);
  std::printf("  \"pinocchio\": %s%s%s,\n", pin ? "\"" : "",
#ifndef LEGDYN_NO_PINOCCHIO
              pin ? pinb_version() : "null",
#else
              "null",
#endif
              pin ? "\"" : "");
  std::printf("  \"opt_function\": \"%s\",\n", legdyn_opt_mass_matrix_name);
  std::printf("  \"compiler\": \"g++ %s\",\n", __VERSION__);
  std::printf("  \"check\": {\n");
  print_diff("M_ours_vs_crba_local", d_local, true);
  print_diff("M_ours_vs_crba_world", d_world, true);
  print_diff("tau_ours_vs_rnea", d_tau, true);
  print_diff("M_batch_vs_single", d_batch, true);
  print_diff("M_opt_vs_single", d_opt, legdyn_opt_mass_matrix_batch != nullptr);
  if (legdyn_opt_mass_matrix_batch) {
    print_diff("M_opt_batch_vs_batch", d_opt_batch, true);
    print_diff("M_opt_batch_soa_vs_batch", d_opt_soa, false);
  }
  std::printf("  },\n  \"check_failed\": %s", failed ? "true" : "false");
  if (failed) {
    std::printf("\n}\n");
    std::fprintf(stderr, "harness: the two sides disagree beyond %g relative: nothing timed\n",
                 TOLERANCE);
    return 3;
  }

  // ---- the cases ----
  double sink = 0.0;
  std::vector<double> out(NM), scratch(32);
  std::vector<Case> cases;
  cases.push_back({"c_mass_matrix", 1.0, [&](size_t iters) {
                     double s = 0.0;
                     int st = 0;
                     size_t k = 0;
                     const double t0 = now_s();
                     for (size_t i = 0; i < iters; ++i) {
                       st |= quadruped_mass_matrix(&in.q[k * NQ], p, out.data());
                       s += out[i % NM];
                       if (++k == static_cast<size_t>(S)) k = 0;
                     }
                     const double t1 = now_s();
                     sink += s + st;
                     return t1 - t0;
                   }});
  if (legdyn_opt_mass_matrix) {
    cases.push_back({"c_mass_matrix_opt", 1.0, [&](size_t iters) {
                       double s = 0.0;
                       int st = 0;
                       size_t k = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         st |= legdyn_opt_mass_matrix(&in.q[k * NQ], p, out.data());
                         s += out[i % NM];
                         if (++k == static_cast<size_t>(S)) k = 0;
                       }
                       const double t1 = now_s();
                       sink += s + st;
                       return t1 - t0;
                     }});
  }
  cases.push_back({"c_mass_matrix_batch", static_cast<double>(S), [&](size_t iters) {
                     int st = 0;
                     const double t0 = now_s();
                     for (size_t i = 0; i < iters; ++i) {
                       st |= quadruped_mass_matrix_batch(S, in.q.data(), NQ, p, 0, batch.data());
                       sink += batch[(i * 7919) % batch.size()];
                     }
                     const double t1 = now_s();
                     sink += st;
                     return t1 - t0;
                   }});
  if (legdyn_opt_mass_matrix_batch) {
    cases.push_back({"c_mass_matrix_opt_batch", static_cast<double>(S), [&](size_t iters) {
                       int st = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         st |= legdyn_opt_mass_matrix_batch(S, in.q.data(), NQ, p, 0,
                                                            opt_batch.data());
                         sink += opt_batch[(i * 7919) % opt_batch.size()];
                       }
                       const double t1 = now_s();
                       sink += st;
                       return t1 - t0;
                     }});
    cases.push_back({"c_mass_matrix_opt_batch_soa", static_cast<double>(S), [&](size_t iters) {
                       int st = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         st |= legdyn_opt_mass_matrix_batch_soa(S, soa_q.data(), S, p, 0,
                                                                soa_M.data());
                         sink += soa_M[(i * 7919) % soa_M.size()];
                       }
                       const double t1 = now_s();
                       sink += st;
                       return t1 - t0;
                     }});
    cases.push_back({"limit_sincos_opt", 1.0, [&](size_t iters) {
                       double s = 0.0;
                       size_t k = 0;
                       const double t0 = now_s();
                       for (size_t i = 0; i < iters; ++i) {
                         legdyn_opt_limit_sincos(&in.q[k * NQ], scratch.data());
                         s += scratch[i % 32];
                         if (++k == static_cast<size_t>(S)) k = 0;
                       }
                       const double t1 = now_s();
                       sink += s;
                       return t1 - t0;
                     }});
  }
  cases.push_back({"c_inverse_dynamics", 1.0, [&](size_t iters) {
                     double s = 0.0;
                     int st = 0;
                     size_t k = 0;
                     const double t0 = now_s();
                     for (size_t i = 0; i < iters; ++i) {
                       st |= quadruped_inverse_dynamics(&in.q[k * NQ], &in.v[k * NV], &in.a[k * NV],
                                                        p, tau.data());
                       s += tau[i % NV];
                       if (++k == static_cast<size_t>(S)) k = 0;
                     }
                     const double t1 = now_s();
                     sink += s + st;
                     return t1 - t0;
                   }});
  cases.push_back({"limit_sincos16", 1.0, [&](size_t iters) {
                     double s = 0.0;
                     size_t k = 0;
                     const double t0 = now_s();
                     for (size_t i = 0; i < iters; ++i) {
                       legdyn_limit_sincos(&in.q[k * NQ], scratch.data());
                       s += scratch[i % 32];
                       if (++k == static_cast<size_t>(S)) k = 0;
                     }
                     const double t1 = now_s();
                     sink += s;
                     return t1 - t0;
                   }});
  cases.push_back({"limit_store484", 1.0, [&](size_t iters) {
                     double s = 0.0;
                     size_t k = 0;
                     const double t0 = now_s();
                     for (size_t i = 0; i < iters; ++i) {
                       legdyn_limit_store(in.q[k * NQ + 6], out.data());
                       s += out[i % NM];
                       if (++k == static_cast<size_t>(S)) k = 0;
                     }
                     const double t1 = now_s();
                     sink += s;
                     return t1 - t0;
                   }});
  cases.push_back({"limit_memset484", 1.0, [&](size_t iters) {
                     double s = 0.0;
                     const double t0 = now_s();
                     for (size_t i = 0; i < iters; ++i) {
                       legdyn_limit_memset(out.data());
                       s += out[i % NM];
                     }
                     const double t1 = now_s();
                     sink += s;
                     return t1 - t0;
                   }});
#ifndef LEGDYN_NO_PINOCCHIO
  if (pin) {
    for (int world = 0; world < 2; ++world) {
      cases.push_back({world ? "pin_crba_world" : "pin_crba_local", 1.0, [&, world](size_t iters) {
                         return pinb_time_crba(pin, in.qp.data(), S, iters, world, &sink);
                       }});
    }
    cases.push_back({"pin_crba_batch_copy", static_cast<double>(S), [&](size_t iters) {
                       double t = 0.0;
                       for (size_t i = 0; i < iters; ++i) {
                         t += pinb_time_crba_copy(pin, in.qp.data(), S, 0, batch.data(), &sink);
                       }
                       return t;
                     }});
    cases.push_back({"pin_rnea", 1.0, [&](size_t iters) {
                       return pinb_time_rnea(pin, in.qp.data(), in.v.data(), in.a.data(), S, iters,
                                             &sink);
                     }});
  }
#endif

  // Calibrate: iterations for about target_ms a measurement (at least one).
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
      const size_t c = (j + r) % cases.size();
      const double t = cases[c].run(iters[c]);
      ns[c].push_back(1e9 * t / (static_cast<double>(iters[c]) * cases[c].per_iter));
    }
  }
  std::printf(",\n  \"repeats\": %d,\n  \"target_ms\": %g,\n  \"batch_states\": %d,\n", repeats,
              target_ms, S);
  std::printf("  \"cases\": {\n");
  for (size_t c = 0; c < cases.size(); ++c) {
    std::printf("    \"%s\": {\"median_ns\": %.6g, \"min_ns\": %.6g, \"iters\": %zu, \"ns\": [",
                cases[c].name.c_str(), median(ns[c]), *std::min_element(ns[c].begin(), ns[c].end()),
                iters[c]);
    for (size_t r = 0; r < ns[c].size(); ++r) {
      std::printf("%s%.6g", r ? ", " : "", ns[c][r]);
    }
    std::printf("]}%s\n", c + 1 < cases.size() ? "," : "");
  }
  std::printf("  },\n  \"sink\": %.17g\n}\n", std::isfinite(sink) ? sink : 0.0);
  for (size_t c = 0; c < cases.size(); ++c) {
    std::fprintf(stderr, "harness: %-22s median %10.1f ns  min %10.1f ns  (%zu iters x %d)\n",
                 cases[c].name.c_str(), median(ns[c]),
                 *std::min_element(ns[c].begin(), ns[c].end()), iters[c], repeats);
  }
#ifndef LEGDYN_NO_PINOCCHIO
  pinb_free(pin);
#endif
  return 0;
}
