#include "test_content.hpp"

#include "pvg/fixed/load.hpp"

namespace pvg::image_test {
namespace {


Vec3<float> vec3(const float (&v)[3]) noexcept { return Vec3<float>(v[0], v[1], v[2]); }

Mat3<float> mat3(const float (&m)[9]) noexcept {
  Mat3<float> out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = m[3 * r + c];
  }
  return out;
}

ChainModel<float, Engine::kMaxDof> chain_of(const fwdata::Chain& in) noexcept {
  ChainModel<float, Engine::kMaxDof> out;
  out.dof = in.dof;
  for (int j = 0; j < fwdata::kMaxDof; ++j) {
    const fwdata::Joint& a = in.joints[j];
    JointSpec<float>& b = out.joints[static_cast<std::size_t>(j)];
    b.origin_rotation = mat3(a.origin_rotation);
    b.origin_position = vec3(a.origin_position);
    b.axis = vec3(a.axis);
    b.link_mass_kg = a.link_mass_kg;
    b.link_com_m = vec3(a.link_com_m);
  }
  out.tool_point_m = vec3(in.tool_point_m);
  out.tool_rotation = mat3(in.tool_rotation);
  out.gravity_mps2 = vec3(in.gravity_mps2);
  return out;
}

}  // namespace

ControllerParams<float> params_of(const fwdata::Params& in) noexcept {
  ControllerParams<float> out;
  out.stiffness_n_per_m = mat3(in.stiffness_n_per_m);
  out.damping_ns_per_m = mat3(in.damping_ns_per_m);
  out.cov_floor_m2 = in.cov_floor_m2;
  out.force_cap_n = in.force_cap_n;
  out.torque_step_cap_nm = in.torque_step_cap_nm;
  out.phase_regularisation_ns = in.phase_regularisation_ns;
  out.max_phase_rate_per_s = in.max_phase_rate_per_s;
  out.tick_rate_hz = in.tick_rate_hz;
  out.default_mode = static_cast<GuideMode>(in.default_mode);
  return out;
}

void model_of(const fwdata::Guide& in, GmrModel<float, Engine::kMaxGaussians>& out) noexcept {
  out.count = in.count;
  for (int e = 0; e < fwdata::kMaxGaussians; ++e) {
    const fwdata::Gaussian& a = in.gaussians[e];
    GmrComponent<float>& b = out.components[static_cast<std::size_t>(e)];
    b.log_prior = a.log_prior;
    b.mean_s = a.mean_s;
    b.inv_var_s = a.inv_var_s;
    b.log_norm_s = a.log_norm_s;
    b.mean_x = vec3(a.mean_x);
    b.slope = vec3(a.slope);
    b.cond_cov = mat3(a.cond_cov);
  }
}

namespace {

GmrModel<float, Engine::kMaxGaussians> g_model_scratch;

#if PVG_CORE_FIXED
// The fixed-point engine's content: the float aggregates → double → the fixed-point
// loader (once, at configure; soft double on the Cortex-M3, never on the tick path).
fixed::GuideModel<Engine::kMaxGaussians> g_fixed_scratch;
GmrModel<double, Engine::kMaxGaussians> g_double_scratch;

Status load_status(fixed::LoadError e) noexcept {
  if (e == fixed::LoadError::ok) return Status::ok;
  return e == fixed::LoadError::non_finite ? Status::non_finite_value : Status::invalid_parameter;
}
#endif

}  // namespace

Status configure_engine(Engine& engine, const fwdata::Content& content) noexcept {
#if PVG_CORE_FIXED
  const ControllerParams<double> pd = convert_params<double>(params_of(content.params));
  fixed::Params p;
  if (const Status s = load_status(fixed::to_fixed_params(pd, p)); s != Status::ok) return s;
  fixed::Chain<Engine::kMaxDof> c;
  if (const Status s = load_status(fixed::to_fixed_chain(convert_chain<double>(chain_of(content.chain)), c));
      s != Status::ok) {
    return s;
  }
  if (const Status s = engine.configure(p, c); s != Status::ok) return s;
  engine.clear_guides();
  for (int n = 0; n < content.guide_count; ++n) {
    model_of(content.guides[n], g_model_scratch);
    g_double_scratch = convert_model<double>(g_model_scratch);
    if (const Status s = load_status(fixed::to_fixed_model(g_double_scratch, pd.cov_floor_m2, g_fixed_scratch));
        s != Status::ok) {
      return s;
    }
    if (const Status s = engine.add_guide(g_fixed_scratch); s != Status::ok) return s;
  }
  return Status::ok;
#else
  if (const Status s = engine.configure(params_of(content.params), chain_of(content.chain)); s != Status::ok) {
    return s;
  }
  engine.clear_guides();
  for (int n = 0; n < content.guide_count; ++n) {
    model_of(content.guides[n], g_model_scratch);
    if (const Status s = engine.add_guide(g_model_scratch); s != Status::ok) return s;
  }
  return Status::ok;
#endif
}

namespace {
// A generated float as the engine's scalar: exact for float; rounded once for fixed.
Engine::Scalar scalar_of(float v) noexcept {
#if PVG_CORE_FIXED
  return Engine::Scalar::from_double(static_cast<double>(v));
#else
  return v;
#endif
}
}  // namespace

void prepare_step(Engine& engine, const fwdata::Input& in, bool honour_reset) noexcept {
  if (honour_reset && (in.flags & fwdata::kResetBefore) != 0) engine.reset();
  engine.set_mode(static_cast<GuideMode>(in.mode));
  if ((in.flags & fwdata::kSetPhasesBefore) != 0) {
    for (int n = 0; n < engine.guide_count(); ++n) engine.set_phase(n, scalar_of(in.phase[n]));
  }
}

Engine::JointVector joint_positions(const fwdata::Input& in) noexcept {
  Engine::JointVector q;
  for (int j = 0; j < fwdata::kMaxDof; ++j) q(j) = scalar_of(in.q_rad[j]);
  return q;
}

Engine::JointVector joint_velocities(const fwdata::Input& in) noexcept {
  Engine::JointVector qd;
  for (int j = 0; j < fwdata::kMaxDof; ++j) qd(j) = scalar_of(in.qd_radps[j]);
  return qd;
}

}  // namespace pvg::image_test
