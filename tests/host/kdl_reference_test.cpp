// Kinematics and gravity of the core's chain against orocos-kdl on the same URDF.
// The KDL chain is built here straight from urdfdom (KDL is a test dependency only),
// with KDL's own frames and its recursive Newton–Euler solver.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>

#include "bundled.hpp"
#include "pvg/robot/chain.hpp"
#include "data_dir.hpp"

namespace pvg {
namespace {

KDL::Frame to_kdl(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return KDL::Frame(KDL::Rotation::Quaternion(x, y, z, w), KDL::Vector(p.position.x, p.position.y, p.position.z));
}

KDL::Chain kdl_chain(const std::string& path, const std::string& root, const std::string& tip) {
  const auto model = urdf::parseURDFFile(path);
  std::vector<urdf::LinkConstSharedPtr> links;
  for (auto l = model->getLink(tip); l && l->name != root; l = l->getParent()) links.push_back(l);
  KDL::Chain chain;
  for (auto it = links.rbegin(); it != links.rend(); ++it) {
    const auto& l = *it;
    const auto& j = l->parent_joint;
    const KDL::Frame origin = to_kdl(j->parent_to_joint_origin_transform);
    KDL::Joint joint = j->type == urdf::Joint::FIXED
                           ? KDL::Joint(j->name, KDL::Joint::None)
                           : KDL::Joint(j->name, origin.p, origin.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z),
                                        KDL::Joint::RotAxis);
    KDL::RigidBodyInertia inertia = KDL::RigidBodyInertia::Zero();
    if (l->inertial) {
      const auto& in = *l->inertial;
      const KDL::Frame com = to_kdl(in.origin);
      inertia = com * KDL::RigidBodyInertia(in.mass, KDL::Vector::Zero(),
                                            KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
    }
    chain.addSegment(KDL::Segment(l->name, joint, origin, inertia));
  }
  return chain;
}

TEST(KdlReference, ForwardKinematicsJacobianAndGravityAgreeOverRandomConfigurations) {
  const std::string path = pvg::test::data_path("robots/panda_like.urdf");
  const KDL::Chain kdl = kdl_chain(path, "panda_link0", "panda_tcp");
  const auto& ours = test::bundled_robot();
  ASSERT_EQ(kdl.getNrOfJoints(), 7u);
  ASSERT_EQ(ours.chain.dof, 7);

  KDL::ChainFkSolverPos_recursive fk(kdl);
  KDL::ChainJntToJacSolver jac_solver(kdl);
  KDL::ChainIdSolver_RNE rne(kdl, KDL::Vector(0, 0, -9.80665));

  std::mt19937_64 rng(7);
  double worst_fk = 0, worst_jac = 0, worst_tau = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    VecN<double, config::kMaxDof> q = VecN<double, config::kMaxDof>::Zero();
    KDL::JntArray kq(7), zero(7), tau(7);
    for (int i = 0; i < 7; ++i) {
      const auto& lim = ours.joints[static_cast<std::size_t>(i)];
      q(i) = std::uniform_real_distribution<double>(lim.lower_rad, lim.upper_rad)(rng);
      kq(static_cast<unsigned>(i)) = q(i);
    }
    KDL::Frame tool;
    ASSERT_GE(fk.JntToCart(kq, tool), 0);
    KDL::Jacobian kjac(7);
    ASSERT_GE(jac_solver.JntToJac(kq, kjac), 0);
    KDL::Wrenches no_wrench(kdl.getNrOfSegments(), KDL::Wrench::Zero());
    ASSERT_GE(rne.CartToJnt(kq, zero, zero, no_wrench, tau), 0);

    const auto pose = forward_kinematics(ours.chain, q);
    const auto jac = geometric_jacobian(ours.chain, pose);
    const auto g = gravity_torques(ours.chain, pose);
    for (int a = 0; a < 3; ++a) {
      worst_fk = std::max(worst_fk, std::fabs(pose.tool_position(a) - tool.p(static_cast<unsigned>(a))));
      for (int b = 0; b < 3; ++b) {
        worst_fk = std::max(worst_fk, std::fabs(pose.tool_rotation(a, b) - tool.M(static_cast<unsigned>(a), static_cast<unsigned>(b))));
      }
    }
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 7; ++c) {
        worst_jac = std::max(worst_jac, std::fabs(jac(r, c) - kjac(static_cast<unsigned>(r), static_cast<unsigned>(c))));
      }
    }
    for (int i = 0; i < 7; ++i) worst_tau = std::max(worst_tau, std::fabs(g(i) - tau(static_cast<unsigned>(i))));
  }
  EXPECT_LE(worst_fk, 1e-9);
  EXPECT_LE(worst_jac, 1e-9);
  EXPECT_LE(worst_tau, 1e-9);
  RecordProperty("worst_fk_m", std::to_string(worst_fk));
  RecordProperty("worst_jacobian", std::to_string(worst_jac));
  RecordProperty("worst_gravity_nm", std::to_string(worst_tau));
  std::printf("worst |Δ| over 2000 configurations: FK %.2e, Jacobian %.2e, gravity %.2e Nm\n", worst_fk, worst_jac,
              worst_tau);
}

}  // namespace
}  // namespace pvg
