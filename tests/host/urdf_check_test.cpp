// The URDF checks before urdfdom (host/robot urdf_check.hpp): what urdfdom would turn
// into a wrong arm (a mass of "3,2" read as 0), a hang (a link with two parents) or a
// silently dropped joint is refused, naming the line, the element and the attribute.
// Each load runs in a child process with a time limit, so a hang fails the test.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <string>

#include "pvg/host/read_file.hpp"
#include "pvg/host/urdf_chain.hpp"
#include "data_dir.hpp"

namespace pvg::host {
namespace {

const std::string kArm = pvg::test::data_path("robots/panda_like.urdf");

std::string bundled_arm() {
  std::string text, error;
  EXPECT_TRUE(read_file(kArm, text, error)) << error;
  return text;
}

// The bundled arm with `from` replaced by `to` (exactly once).
std::string arm_with(const std::string& from, const std::string& to) {
  std::string text = bundled_arm();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from << " appears twice";
  return text.replace(at, from.size(), to);
}

// "ok", the loader's error message, or "hang"/"crash" when the child does not return.
std::string load(const std::string& text, const std::string& root = "panda_link0", const std::string& tip = "panda_tcp") {
  int fds[2];
  if (::pipe(fds) != 0) return "pipe";
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(fds[0]);
    ::alarm(10);
#if !defined(__SANITIZE_ADDRESS__)  // ASan reserves terabytes of address space up front
    const rlimit memory{1u << 30, 1u << 30};  // a runaway walk stops at 1 GiB, not the machine's
    ::setrlimit(RLIMIT_AS, &memory);
#endif
    UrdfChain chain;
    UrdfError error;
    const std::string result = load_urdf_chain_text(text, "arm.urdf", root, tip, chain, error) ? "ok" : error.message;
    (void)!::write(fds[1], result.data(), result.size());
    ::_exit(0);
  }
  ::close(fds[1]);
  std::string out;
  char buf[512];
  for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  if (WIFSIGNALED(status)) return WTERMSIG(status) == SIGALRM ? "hang" : "crash (signal " + std::to_string(WTERMSIG(status)) + ")";
  return out;
}

TEST(UrdfCheck, TheBundledArmLoads) { EXPECT_EQ(load(bundled_arm()), "ok"); }

TEST(UrdfCheck, AMassThatIsNotANumberIsRefusedNamingLinkAndAttribute) {
  // urdfdom reads this link without its inertial: the arm loses 3.2 kg, pvg pack says ok.
  EXPECT_EQ(load(arm_with(R"(<mass value="3.228604"/>)", R"(<mass value="3,2"/>)")),
            R"(arm.urdf:31: link 'panda_link3' <mass>: value="3,2": '3,2' is not a number)");
}

TEST(UrdfCheck, EveryInertialOfAMovingLinkIsChecked) {
  struct Case {
    std::string from, to, expected;
  };
  const Case cases[] = {
      {R"(<mass value="3.228604"/>)", R"(<mass value="0"/>)", "link 'panda_link3' <mass>: value=\"0\": must be > 0 kg"},
      {R"(<mass value="3.228604"/>)", R"(<mass value="-2"/>)", "must be > 0 kg"},
      {R"(<mass value="3.228604"/>)", R"(<mass value="nan"/>)", "'nan' is not finite"},
      {R"(<mass value="3.228604"/>)", R"(<mass value="1e999"/>)", "'1e999' is not a number"},
      {R"(<mass value="3.228604"/>)", "", "link 'panda_link3' <inertial>: no <mass>"},
      {R"(ixx="0.037242")", R"(ixx="-0.037242")", "link 'panda_link3' <inertia>: not positive definite"},
      {R"(ixx="0.037242" ixy="0")", R"(ixx="0.037242" ixy="0.5")", "link 'panda_link3' <inertia>: not positive definite"},
      {R"(ixx="0.037242")", "", "link 'panda_link3' <inertia>: missing attribute 'ixx'"},
      {R"(xyz="0.027518 0.039252 -0.066502")", R"(xyz="0.027518 0.039252")",
       "link 'panda_link3' <inertial> <origin>: xyz=\"0.027518 0.039252\": expected 3 numbers"},
      // The hand is fixed to link 7: its mass is carried too.
      {R"(<mass value="0.73"/>)", R"(<mass value="0,73"/>)", "link 'panda_hand' <mass>"},
  };
  for (const Case& c : cases) {
    const std::string e = load(arm_with(c.from, c.to));
    EXPECT_NE(e.find(c.expected), std::string::npos) << c.to << "\n  got: " << e;
  }
}

TEST(UrdfCheck, NumbersOfTheJointsAreChecked) {
  EXPECT_NE(load(arm_with(R"(<origin xyz="0 -0.316 0")", R"(<origin xyz="0 -0,316 0")"))
                .find("joint 'panda_joint3' <origin>: xyz=\"0 -0,316 0\": '-0,316' is not a number"),
            std::string::npos);
  const std::string axis = load(arm_with(R"(<parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963268 0 0"/><axis xyz="0 0 1"/>)",
                                         R"(<parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963268 0 0"/><axis xyz="0 0 0"/>)"));
  EXPECT_NE(axis.find("joint 'panda_joint4' <axis>: length 0"), std::string::npos) << axis;
  // Found by fuzzing: urdfdom splits numbers at spaces only and drops an inertial whose
  // origin reads "0.1\n" (the link's mass became 0).
  EXPECT_NE(load(arm_with(R"(xyz="0.027518 0.039252 -0.066502")", "xyz=\"0.027518 0.039252\n-0.066502\""))
                .find("link 'panda_link3' <inertial> <origin>: xyz=\"0.027518 0.039252\n-0.066502\": a tab or line break; "
                      "separate the numbers by spaces"),
            std::string::npos);
  // Found by fuzzing: urdfdom reads an <axis> without xyz as (0, 0, 0).
  const std::string no_xyz = load(arm_with(R"(<parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963268 0 0"/><axis xyz="0 0 1"/>)",
                                           R"(<parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963268 0 0"/><axis/>)"));
  EXPECT_NE(no_xyz.find("joint 'panda_joint4' <axis>: missing attribute 'xyz'"), std::string::npos) << no_xyz;
  EXPECT_NE(load(arm_with(R"(effort="87" velocity="2.175"/>
  </joint>
  <link name="panda_link2">)",
                          R"(effort="eighty" velocity="2.175"/>
  </joint>
  <link name="panda_link2">)"))
                .find("joint 'panda_joint1' <limit>: effort=\"eighty\""),
            std::string::npos);
}

// A link with two parents: urdfdom's parent walk never ends (memory grows by about
// 200 MB/s) or, with the other joint first, drops one and accepts the file.
TEST(UrdfCheck, ALinkWithTwoParentsIsRefusedWhicheverJointComesFirst) {
  const std::string extra = R"(<joint name="extra" type="fixed"><parent link="panda_link1"/><child link="panda_link5"/></joint>)";
  const std::string after = arm_with("</robot>", extra + "</robot>");
  const std::string e1 = load(after);
  EXPECT_NE(e1.find("joint 'extra': link 'panda_link5' already has the parent joint 'panda_joint5'"), std::string::npos)
      << e1;
  const std::string before = arm_with(R"(<link name="panda_link0">)", extra + R"(<link name="panda_link0">)");
  const std::string e2 = load(before);
  EXPECT_NE(e2.find("link 'panda_link5' already has the parent joint 'extra'"), std::string::npos) << e2;
}

TEST(UrdfCheck, ACycleOfJointsIsRefused) {
  const std::string cycle = R"(<robot name="c">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
  <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
  <joint name="ca" type="fixed"><parent link="c"/><child link="a"/></joint>
</robot>)";
  const std::string e = load(cycle, "a", "c");
  const bool names_a_cycle_joint = e.find("joint 'ab' closes a cycle of joints") != std::string::npos ||
                                   e.find("joint 'bc' closes a cycle of joints") != std::string::npos ||
                                   e.find("joint 'ca' closes a cycle of joints") != std::string::npos;
  EXPECT_TRUE(names_a_cycle_joint) << e;
  const std::string self = R"(<robot name="s"><link name="a"/><joint name="aa" type="fixed"><parent link="a"/><child link="a"/></joint></robot>)";
  EXPECT_NE(load(self, "a", "a").find("joint 'aa': connects link 'a' to itself"), std::string::npos);
}

TEST(UrdfCheck, MoreMovingJointsThanTheCoreHoldsAreRefusedNamingTheFirstOneTooMany) {
  std::string text = R"(<robot name="long"><link name="l0"/>)";
  const int n = config::kMaxDof + 1;
  for (int i = 1; i <= n; ++i) {
    const std::string l = "l" + std::to_string(i);
    text += "<link name=\"" + l + R"("><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>)";
    text += "<joint name=\"j" + std::to_string(i) + R"(" type="continuous"><parent link="l)" + std::to_string(i - 1) +
            R"("/><child link=")" + l + R"("/><axis xyz="0 0 1"/></joint>)";
  }
  text += "</robot>";
  const std::string e = load(text, "l0", "l" + std::to_string(n));
  EXPECT_NE(e.find("joint 'j" + std::to_string(n) + "' is moving joint " + std::to_string(n) +
                   " between 'l0' and 'l" + std::to_string(n) + "'; the core holds at most " +
                   std::to_string(config::kMaxDof) + " (PVG_MAX_DOF)"),
            std::string::npos)
      << e;
}

TEST(UrdfCheck, TheXmlItselfIsChecked) {
  for (const std::string& broken : {std::string("<robot><link name='a'>"), std::string(2000, '<') + "robot>", std::string("<robot")}) {
    const std::string e = load(broken);
    EXPECT_EQ(e.rfind("arm.urdf", 0), 0u) << e;
  }
  EXPECT_NE(load(arm_with(R"(<link name="panda_link2">)", R"(<link name="panda_link1">)")).find("link 'panda_link1' is defined twice"),
            std::string::npos);
  std::string deep = "<robot>";
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  EXPECT_NE(load(deep).find("elements nested deeper than 32"), std::string::npos);  // TinyXML would recurse that deep
  EXPECT_NE(load(std::string("<robot>\0</robot>", 16)).find("NUL byte"), std::string::npos);
  // Found by fuzzing: a UTF-8 lead byte cut off at the end made TinyXML read past the text.
  EXPECT_EQ(load("<robot name=\"r\">\n<link name=\"a \xe2"), "arm.urdf:2: not UTF-8 text (byte 31)");
  EXPECT_EQ(load("<robot name=\"\xff\"/>"), "arm.urdf:1: not UTF-8 text (byte 13)");
  EXPECT_NE(load(arm_with(R"(<parent link="panda_link6"/>)", R"(<parent link="panda_link66"/>)"))
                .find("joint 'panda_joint7': parent link 'panda_link66' does not exist"),
            std::string::npos);
}

}  // namespace
}  // namespace pvg::host
