#include "pvg/host/mujoco_arm.hpp"

#include <mujoco/mujoco.h>

#include <cstring>

#include "pvg/host/sim_world.hpp"

namespace pvg::host {

std::unique_ptr<MujocoArm> MujocoArm::load(const std::string& mjcf, std::string& error) {
  // MuJoCo 2.2 reads XML from files or a virtual file system: use the latter.
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const char* name = "world.xml";
  if (mj_makeEmptyFileVFS(&vfs, name, static_cast<int>(mjcf.size())) != 0) {
    error = "MuJoCo: cannot allocate the model text";
    return nullptr;
  }
  const int idx = mj_findFileVFS(&vfs, name);
  std::memcpy(vfs.filedata[idx], mjcf.data(), mjcf.size());
  char msg[1024] = "";
  mjModel* m = mj_loadXML(name, &vfs, msg, sizeof msg);
  mj_deleteVFS(&vfs);
  if (!m) {
    error = std::string("MuJoCo: ") + msg;
    return nullptr;
  }
  mjData* d = mj_makeData(m);
  return std::unique_ptr<MujocoArm>(new MujocoArm(m, d));
}

MujocoArm::MujocoArm(mjModel* m, mjData* d) : model_(m), data_(d) {
  dof_ = model_->nu;
  tool_site_ = mj_name2id(model_, mjOBJ_SITE, kToolSite);
  tool_body_ = model_->site_bodyid[tool_site_];
  mj_forward(model_, data_);
}

MujocoArm::~MujocoArm() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

double MujocoArm::timestep_s() const { return model_->opt.timestep; }
double MujocoArm::time_s() const { return data_->time; }

void MujocoArm::set_joint_positions(const std::vector<double>& q) {
  for (int i = 0; i < dof_; ++i) {
    const int j = model_->actuator_trnid[2 * i];
    data_->qpos[model_->jnt_qposadr[j]] = q[static_cast<std::size_t>(i)];
    data_->qvel[model_->jnt_dofadr[j]] = 0;
  }
  mj_forward(model_, data_);
  com_current_ = false;
}

std::vector<double> MujocoArm::joint_positions() const {
  std::vector<double> q(static_cast<std::size_t>(dof_));
  for (int i = 0; i < dof_; ++i) q[static_cast<std::size_t>(i)] = data_->qpos[model_->jnt_qposadr[model_->actuator_trnid[2 * i]]];
  return q;
}

std::vector<double> MujocoArm::joint_velocities() const {
  std::vector<double> v(static_cast<std::size_t>(dof_));
  for (int i = 0; i < dof_; ++i) v[static_cast<std::size_t>(i)] = data_->qvel[model_->jnt_dofadr[model_->actuator_trnid[2 * i]]];
  return v;
}

void MujocoArm::set_joint_torques(const std::vector<double>& tau) {
  for (int i = 0; i < dof_; ++i) data_->ctrl[i] = tau[static_cast<std::size_t>(i)];
}

void MujocoArm::set_wrist_force(const Vec3<double>& f) { set_wrist_wrench(f, Vec3<double>::Zero()); }

void MujocoArm::clear_wrist_wrench() {
  for (int a = 0; a < 6; ++a) data_->xfrc_applied[6 * tool_body_ + a] = 0;
}

void MujocoArm::set_wrist_wrench(const Vec3<double>& f, const Vec3<double>& moment_nm) {
  // xfrc_applied acts at the body's centre of mass: add the moment of the force about it
  // so the push is at the tool point.
  if (!com_current_) {
    mj_kinematics(model_, data_);
    mj_comPos(model_, data_);
    com_current_ = true;
  }
  double* w = data_->xfrc_applied + 6 * tool_body_;
  const double* p = data_->site_xpos + 3 * tool_site_;
  const double* c = data_->xipos + 3 * tool_body_;
  const Vec3<double> r(p[0] - c[0], p[1] - c[1], p[2] - c[2]);
  const Vec3<double> m = cross(r, f);
  for (int a = 0; a < 3; ++a) {
    w[a] = f(a);
    w[3 + a] = m(a) + moment_nm(a);
  }
}

void MujocoArm::step() {
  mj_step(model_, data_);
  com_current_ = false;
}
void MujocoArm::update_kinematics() {
  mj_kinematics(model_, data_);
  com_current_ = false;  // the centres of mass are not updated
}

void MujocoArm::update_state() {
  mj_kinematics(model_, data_);
  mj_comPos(model_, data_);
  mj_comVel(model_, data_);
  com_current_ = true;
}

void MujocoArm::set_joint_state(int joint, double q_rad, double qd_radps) {
  const int j = model_->actuator_trnid[2 * joint];
  data_->qpos[model_->jnt_qposadr[j]] = q_rad;
  data_->qvel[model_->jnt_dofadr[j]] = qd_radps;
  com_current_ = false;
}

Mat3<double> MujocoArm::tool_rotation() const {
  const double* r = data_->site_xmat + 9 * tool_site_;  // row-major
  Mat3<double> out;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) out(i, k) = r[3 * i + k];
  }
  return out;
}

Vec3<double> MujocoArm::tool_velocity() const {
  double v[6];
  mj_objectVelocity(model_, data_, mjOBJ_SITE, tool_site_, v, 0);
  return {v[3], v[4], v[5]};
}

Vec3<double> MujocoArm::tool_angular_velocity() const {
  double v[6];
  mj_objectVelocity(model_, data_, mjOBJ_SITE, tool_site_, v, 0);
  return {v[0], v[1], v[2]};
}

Vec3<double> MujocoArm::tool_position() const {
  const double* p = data_->site_xpos + 3 * tool_site_;
  return {p[0], p[1], p[2]};
}

std::vector<Contact> MujocoArm::cupboard_contacts() const {
  std::vector<Contact> out;
  const std::size_t prefix = std::strlen(kCupboardPrefix);
  for (int i = 0; i < data_->ncon; ++i) {
    const mjContact& c = data_->contact[i];
    if (c.dist > 0) continue;  // within margin, not touching
    std::string a = mj_id2name(model_, mjOBJ_GEOM, c.geom1) ? mj_id2name(model_, mjOBJ_GEOM, c.geom1) : "";
    std::string b = mj_id2name(model_, mjOBJ_GEOM, c.geom2) ? mj_id2name(model_, mjOBJ_GEOM, c.geom2) : "";
    if (a.compare(0, prefix, kCupboardPrefix) == 0) std::swap(a, b);
    if (b.compare(0, prefix, kCupboardPrefix) != 0) continue;
    out.push_back({a, b, -c.dist});
  }
  return out;
}

}  // namespace pvg::host
