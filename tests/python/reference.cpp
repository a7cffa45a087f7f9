// The C++ side of tests/python/test_pvg.py's bit-exactness checks: GMR evaluations and
// engine ticks computed with the core directly (as the host tools configure it), printed
// as hexadecimal floats, which Python reads back exactly.
//
//   pvg_python_reference GUIDES.json URDF
//     eval G S mean[3] jacobian[3] covariance[9]          guide G, phase S = k/40
//     tick SCALAR MODE K q[dof] qd[dof] torque[dof] force[3] phase[n] weight[n] faults
// Ticks: per scalar (float, double, fixed) and mode (zero, soft, hard), 200 ticks of a
// joint path around the ready pose; q and qd are printed so Python feeds the same bits.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pvg/fixed/engine.hpp"
#include "pvg/fixed/load.hpp"
#include "pvg/gmr/evaluate.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/host/gmm.hpp"
#include "pvg/host/guide_set.hpp"
#include "pvg/host/urdf_chain.hpp"

namespace {

using namespace pvg;

constexpr int kTicks = 200;
constexpr double kReady[7] = {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785};  // [rad]

void print(const char* tag, const std::vector<double>& values) {
  std::printf("%s", tag);
  for (double v : values) std::printf(" %a", v);
}

template <typename S>
int run(const char* scalar, const host::UrdfChain& robot, const std::vector<host::CoreGmr>& models) {
  const ControllerParams<double> pd;
  for (GuideMode mode : {GuideMode::zero, GuideMode::soft, GuideMode::hard}) {
    GuideEngine<S> engine;
    Status s = Status::ok;
    if constexpr (std::is_same_v<S, fixed::Scalar>) {
      fixed::Params px;
      fixed::Chain<config::kMaxDof> cx;
      if (fixed::to_fixed_params(pd, px) != fixed::LoadError::ok) return 1;
      if (fixed::to_fixed_chain(robot.chain, cx) != fixed::LoadError::ok) return 1;
      s = engine.configure(px, cx);
      for (const auto& m : models) {
        fixed::GuideModel<config::kMaxGaussians> mx;
        if (fixed::to_fixed_model(m, pd.cov_floor_m2, mx) != fixed::LoadError::ok) return 1;
        if (engine.add_guide(mx) != Status::ok) return 1;
      }
    } else {
      s = engine.configure(convert_params<S>(pd), convert_chain<S>(robot.chain));
      for (const auto& m : models) {
        if (engine.add_guide(convert_model<S>(m)) != Status::ok) return 1;
      }
    }
    if (s != Status::ok) return 1;
    engine.set_mode(mode);
    const int dof = robot.chain.dof;
    for (int k = 0; k < kTicks; ++k) {
      typename GuideEngine<S>::JointVector q = GuideEngine<S>::JointVector::Zero(), qd = q;
      std::vector<double> qv, qdv;
      for (int j = 0; j < dof; ++j) {
        const double w = 2.0 + 0.5 * j;  // [rad/s]
        qv.push_back(kReady[j] + 0.15 * std::sin(w * k * 1e-3 + j));
        qdv.push_back(0.15 * w * std::cos(w * k * 1e-3 + j));
        q(j) = math::cst<S>(qv.back());
        qd(j) = math::cst<S>(qdv.back());
      }
      const auto& out = engine.tick(q, qd);
      std::vector<double> torque, force, phase, weight;
      for (int j = 0; j < dof; ++j) torque.push_back(math::to_double(out.torque_nm(j)));
      for (int a = 0; a < 3; ++a) force.push_back(math::to_double(out.force_n(a)));
      for (int n = 0; n < engine.guide_count(); ++n) {
        phase.push_back(math::to_double(out.phase[static_cast<std::size_t>(n)]));
        weight.push_back(math::to_double(out.weight[static_cast<std::size_t>(n)]));
      }
      std::printf("tick %s %s %d", scalar, to_string(mode), k);
      print(" q", qv);
      print(" qd", qdv);
      print(" torque", torque);
      print(" force", force);
      print(" phase", phase);
      print(" weight", weight);
      std::printf(" faults %u\n", static_cast<unsigned>(out.faults.bits));
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: pvg_python_reference GUIDES.json URDF\n");
    return 2;
  }
  host::GuideSet set;
  if (const std::string e = host::read_guide_set(argv[1], set); !e.empty()) {
    std::fprintf(stderr, "%s\n", e.c_str());
    return 1;
  }
  host::UrdfChain robot;
  host::UrdfError error;
  if (!host::load_urdf_chain(argv[2], "panda_link0", "panda_tcp", robot, error)) {
    std::fprintf(stderr, "%s\n", error.message.c_str());
    return 1;
  }
  std::vector<host::CoreGmr> models;
  for (std::size_t n = 0; n < set.guides.size(); ++n) {
    host::CoreGmr m;
    if (const std::string e = host::precompute_gmr(set.guides[n].gmm, m); !e.empty()) return 1;
    models.push_back(m);
    for (int k = 0; k <= 40; ++k) {
      const double s = k / 40.0;
      const GmrSample<double> g = evaluate_gmr(m, s, 0.0);
      std::printf("eval %zu %a", n, s);
      for (int a = 0; a < 3; ++a) std::printf(" %a", g.mean(a));
      for (int a = 0; a < 3; ++a) std::printf(" %a", g.d_mean_ds(a));
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) std::printf(" %a", g.cov(a, b));
      std::printf("\n");
    }
  }
  if (run<float>("float", robot, models) != 0 || run<double>("double", robot, models) != 0 ||
      run<fixed::Scalar>("fixed", robot, models) != 0) {
    std::fprintf(stderr, "pvg_python_reference: the engine refused the guides or the robot\n");
    return 1;
  }
  return 0;
}
