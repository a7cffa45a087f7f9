// Engine: the core's GuideEngine in float (the M4F's scalar), double or fixed point (the
// M3's), configured from a guide set, a URDF and controller parameters the way the host
// tools do (precompute_gmr in double, then the scalar's conversion), ticked from numpy.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>

#include "bindings.hpp"
#include "pvg/fixed/engine.hpp"
#include "pvg/fixed/load.hpp"
#include "pvg/guide/engine.hpp"
#include "pvg/host/gmm.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "python_types.hpp"

namespace pvg::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

GuideMode parse_mode(const std::string& text) {
  for (GuideMode m : {GuideMode::zero, GuideMode::soft, GuideMode::hard}) {
    if (text == to_string(m)) return m;
  }
  throw Error("mode '" + text + "': zero, soft or hard");
}

class EngineBase {
 public:
  virtual ~EngineBase() = default;
  virtual py::dict tick(const Array& q_rad, const Array& qd_radps) = 0;
  virtual void set_mode(GuideMode mode) = 0;
  virtual GuideMode mode() const = 0;
  virtual void reset() = 0;
  virtual int guide_count() const = 0;
  virtual double tick_period_s() const = 0;
};

template <typename S>
class EngineOf final : public EngineBase {
 public:
  using Engine = GuideEngine<S>;

  EngineOf(const host::UrdfChain& robot, const ControllerParams<double>& params, const std::vector<host::CoreGmr>& models)
      : dof_(robot.chain.dof) {
    Status s = Status::ok;
    if constexpr (std::is_same_v<S, fixed::Scalar>) {
      fixed::Params px;
      fixed::Chain<config::kMaxDof> cx;
      if (const auto e = fixed::to_fixed_params(params, px); e != fixed::LoadError::ok) {
        throw Error(std::string("params: fixed point: ") + to_string(e));
      }
      if (const auto e = fixed::to_fixed_chain(robot.chain, cx); e != fixed::LoadError::ok) {
        throw Error(std::string("urdf: fixed point: ") + to_string(e));
      }
      s = engine_.configure(px, cx);
    } else {
      s = engine_.configure(convert_params<S>(params), convert_chain<S>(robot.chain));
    }
    if (s != Status::ok) throw Error(std::string("engine: ") + to_string(s));
    for (std::size_t n = 0; n < models.size(); ++n) {
      if constexpr (std::is_same_v<S, fixed::Scalar>) {
        fixed::GuideModel<config::kMaxGaussians> mx;
        if (const auto e = fixed::to_fixed_model(models[n], params.cov_floor_m2, mx); e != fixed::LoadError::ok) {
          throw Error("guide " + std::to_string(n) + ": fixed point: " + to_string(e));
        }
        s = engine_.add_guide(mx);
      } else {
        s = engine_.add_guide(convert_model<S>(models[n]));
      }
      if (s != Status::ok) throw Error("guide " + std::to_string(n) + ": " + to_string(s));
    }
  }

  py::dict tick(const Array& q_rad, const Array& qd_radps) override {
    typename Engine::JointVector q = Engine::JointVector::Zero(), qd = Engine::JointVector::Zero();
    read_joints(q_rad, "q", q);
    read_joints(qd_radps, "qd", qd);
    const auto& out = engine_.tick(q, qd);
    const int guides = engine_.guide_count();
    py::dict d;
    d["torque_nm"] = joints(out.torque_nm);
    d["gravity_nm"] = joints(out.gravity_nm);
    d["force_n"] = vec3(out.force_n);
    d["tool_position_m"] = vec3(out.tool_position_m);
    d["tool_velocity_mps"] = vec3(out.tool_velocity_mps);
    py::array_t<double> phase(guides), weight(guides), guide_force({py::ssize_t{guides}, py::ssize_t{3}});
    auto p = phase.mutable_unchecked<1>();
    auto w = weight.mutable_unchecked<1>();
    auto f = guide_force.mutable_unchecked<2>();
    for (int n = 0; n < guides; ++n) {
      const auto i = static_cast<std::size_t>(n);
      p(n) = math::to_double(out.phase[i]);
      w(n) = math::to_double(out.weight[i]);
      for (int a = 0; a < 3; ++a) f(n, a) = math::to_double(out.guide_force_n[i](a));
    }
    d["phase"] = phase;
    d["weight"] = weight;
    d["guide_force_n"] = guide_force;
    d["faults"] = out.faults.bits;
    return d;
  }

  void set_mode(GuideMode mode) override { engine_.set_mode(mode); }
  GuideMode mode() const override { return engine_.mode(); }
  void reset() override { engine_.reset(); }
  int guide_count() const override { return engine_.guide_count(); }
  double tick_period_s() const override { return math::to_double(engine_.tick_period_s()); }

 private:
  void read_joints(const Array& a, const char* name, typename Engine::JointVector& out) const {
    if (a.ndim() != 1 || a.shape(0) != dof_) {
      throw Error(std::string(name) + ": expected " + std::to_string(dof_) + " joint values, got an array of " +
                  std::to_string(a.size()));
    }
    const auto r = a.unchecked<1>();
    for (int j = 0; j < dof_; ++j) out(j) = math::cst<S>(r(j));
  }
  py::array_t<double> joints(const typename Engine::JointVector& v) const {
    py::array_t<double> a(dof_);
    auto r = a.mutable_unchecked<1>();
    for (int j = 0; j < dof_; ++j) r(j) = math::to_double(v(j));
    return a;
  }
  static py::array_t<double> vec3(const Vec3<S>& v) {
    py::array_t<double> a(3);
    auto r = a.mutable_unchecked<1>();
    for (int i = 0; i < 3; ++i) r(i) = math::to_double(v(i));
    return a;
  }

  Engine engine_;
  int dof_;
};

std::unique_ptr<EngineBase> make_engine(const PyGuideSet& guides, const std::string& urdf, const py::object& params,
                                        const std::string& scalar, const std::string& root, const std::string& tip) {
  host::UrdfChain robot;
  host::UrdfError error;
  if (!host::load_urdf_chain(urdf.empty() ? default_urdf() : urdf, root, tip, robot, error)) throw Error(error.message);
  const ControllerParams<double> p = controller_params(params);
  std::vector<host::CoreGmr> models;
  for (std::size_t n = 0; n < guides.set.guides.size(); ++n) {
    host::CoreGmr m;
    if (std::string e = host::precompute_gmr(guides.set.guides[n].gmm, m); !e.empty()) {
      throw Error("guide " + std::to_string(n) + " ('" + guides.set.guides[n].name + "'): " + e);
    }
    models.push_back(m);
  }
  if (scalar == "float") return std::make_unique<EngineOf<float>>(robot, p, models);
  if (scalar == "double") return std::make_unique<EngineOf<double>>(robot, p, models);
  if (scalar == "fixed") return std::make_unique<EngineOf<fixed::Scalar>>(robot, p, models);
  throw Error("scalar '" + scalar + "': float, double or fixed");
}

}  // namespace

void bind_engine(py::module_& m) {
  py::class_<EngineBase>(m, "Engine",
                         "The core's guide engine (eq. 9-20) on one scalar: float (the M4F's), double or fixed "
                         "(the M3's Q formats), configured as the firmware is from the same guides, robot and params")
      .def(py::init(&make_engine), py::arg("guides"), py::kw_only(), py::arg("urdf") = "",
           py::arg("params") = py::none(), py::arg("scalar") = "float", py::arg("root") = "panda_link0",
           py::arg("tip") = "panda_tcp")
      .def("tick", &EngineBase::tick, py::arg("q_rad"), py::arg("qd_radps"),
           "One control tick: a dict of numpy arrays (torque_nm, gravity_nm, force_n, tool_position_m, "
           "tool_velocity_mps, phase, weight, guide_force_n) and faults (TickFault bits)")
      .def_property(
          "mode", [](const EngineBase& e) { return std::string(to_string(e.mode())); },
          [](EngineBase& e, const std::string& mode) { e.set_mode(parse_mode(mode)); }, "zero, soft or hard")
      .def("reset", &EngineBase::reset, "Carts to phase 0, torque history cleared")
      .def_property_readonly("guide_count", &EngineBase::guide_count)
      .def_property_readonly("tick_period_s", &EngineBase::tick_period_s);
}

}  // namespace pvg::python
