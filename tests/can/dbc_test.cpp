// The protocol table (pvg/can/messages.hpp) against the encoders: every signal decoded
// generically from a frame the codec built gives back the value that went in; and the
// committed docs/pvg.dbc is what the table generates.
#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "pvg/can/emcy.hpp"
#include "pvg/can/nmt.hpp"
#include "pvg/can/sdo.hpp"
#include "pvg/can/secured_messages.hpp"
#include "pvg/can/sync.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/dbc.hpp"
#include "data_dir.hpp"

namespace pvg::host {
namespace {

const can::SignalSpec& signal(const can::MessageSpec& m, const char* name) {
  for (int i = 0; i < m.signal_count; ++i) {
    if (std::strcmp(m.signals[i].name, name) == 0) return m.signals[i];
  }
  ADD_FAILURE() << m.name << " has no signal " << name;
  return m.signals[0];
}

std::int64_t get(const hal::CanFrame& f, can::BusProfile p, const char* name, int slot = 0) {
  int node = 0;
  const can::MessageSpec* m = find_message(f.id, p, 7, node);
  if (m == nullptr) {
    ADD_FAILURE() << "no message for id " << f.id;
    return 0;
  }
  EXPECT_EQ(can::message_length(*m, p, 7), f.length) << m->name;
  EXPECT_EQ(can::message_is_fd(*m, p), f.fd) << m->name;
  return raw_signal(f, signal(*m, name), slot);
}

TEST(ProtocolTable, MatchesTheFeedbackAndCommandEncoders) {
  for (can::BusProfile p : {can::BusProfile::fd, can::BusProfile::classic}) {
    const can::DriveFeedback fb{0x1627, -7654321, 98765};
    const can::FeedbackFrames frames = can::encode_feedback(p, 4, 33, fb);
    EXPECT_EQ(get(frames.frames[0], p, "Counter"), 33);
    EXPECT_EQ(get(frames.frames[0], p, "CRC"), frames.frames[0].data[0]);
    EXPECT_EQ(get(frames.frames[0], p, "Statusword"), 0x1627);
    EXPECT_EQ(get(frames.frames[0], p, "Position"), -7654321);
    EXPECT_EQ(get(frames.frames[p == can::BusProfile::fd ? 0 : 1], p, "Velocity"), 98765);
  }
  can::DriveCommand cmds[7];
  for (int i = 0; i < 7; ++i) cmds[i] = {static_cast<std::uint16_t>(0x0F + i), static_cast<std::int16_t>(-1000 + 333 * i)};
  const hal::CanFrame fd = can::encode_fd_command(5, cmds, 7);
  for (int slot = 0; slot < 7; ++slot) {
    EXPECT_EQ(get(fd, can::BusProfile::fd, "Controlword", slot), cmds[slot].controlword);
    EXPECT_EQ(get(fd, can::BusProfile::fd, "TargetTorque", slot), cmds[slot].torque_permille);
  }
  const hal::CanFrame cl = can::encode_classic_command(6, 8, cmds[5]);
  EXPECT_EQ(get(cl, can::BusProfile::classic, "TargetTorque"), cmds[5].torque_permille);
}

TEST(ProtocolTable, MatchesTheCanopenAndHostLinkEncoders) {
  const auto p = can::BusProfile::fd;
  EXPECT_EQ(get(can::encode_nmt(can::NmtCommand::reset_node, 3), p, "Command"), 0x81);
  EXPECT_EQ(get(can::encode_sync(99), p, "Counter"), 99);
  can::Emergency e;
  e.error_code = 0x8250;
  e.error_register = 0x11;
  EXPECT_EQ(get(can::encode_emcy(2, e), p, "ErrorCode"), 0x8250);
  EXPECT_EQ(get(can::encode_sdo_download(3, {0x6060, 0}, 10, 1), p, "Index"), 0x6060);
  EXPECT_EQ(get(can::encode_sdo_upload_response(3, {0x6076, 0}, 87000, 4), p, "Data"), 87000);
  EXPECT_EQ(get(can::encode_heartbeat(7, can::NmtState::operational), p, "State"), 5);
  EXPECT_EQ(get(can::encode_host_command(p, {9, can::HostCommandKind::set_mode, 1}), p, "Argument"), 1);
  can::HostForce f;
  f.force_centi_n[1] = -4321;
  EXPECT_EQ(get(can::encode_host_force(p, 1, f), p, "ForceY"), -4321);
  EXPECT_EQ(get(can::encode_host_guide(p, 1, {1, 9000, 1234}), p, "Weight"), 1234);
  EXPECT_EQ(get(can::encode_host_counter(p, 1, {3, 0xCAFEBABE}), p, "Value"), 0xCAFEBABE);
  EXPECT_EQ(get(can::encode_host_event(p, 1, {can::HostEvent::task_complete, 1, 9001}), p, "Phase"), 9001);
  can::HostStatus st;
  st.drives_enabled = 0x55;
  EXPECT_EQ(get(can::encode_host_status(p, 1, st), p, "DrivesEnabled"), 0x55);
  EXPECT_EQ(get(can::encode_host_ack(p, 1, {9, can::HostCommandKind::enable, 0}, can::HostResult::not_now), p, "Result"), 3);
}

TEST(ProtocolTable, IdentifiersOutsideTheProtocolAreNotFound) {
  int node = 0;
  EXPECT_EQ(find_message(0x1F0, can::BusProfile::fd, 7, node), nullptr);
  EXPECT_EQ(find_message(0x188, can::BusProfile::fd, 7, node), nullptr);  // node 8 of 7
  EXPECT_EQ(find_message(0x283, can::BusProfile::fd, 7, node), nullptr);  // classic-only TPDO2
  ASSERT_NE(find_message(0x283, can::BusProfile::classic, 7, node), nullptr);
  EXPECT_EQ(node, 3);
}

TEST(ProtocolTable, CommittedDbcIsTheGeneratedOne) {
  std::string committed, err;
  ASSERT_TRUE(read_file(pvg::test::data_path("../../docs/pvg.dbc"), committed, err)) << err;
  EXPECT_EQ(committed, make_dbc(can::BusProfile::fd, 7)) << "regenerate with: pvg dbc -o docs/pvg.dbc";
  const std::string classic = make_dbc(can::BusProfile::classic, 7);
  EXPECT_NE(classic.find("BO_ 643 VELOCITY_3: 6 DRIVE_3"), std::string::npos);
  EXPECT_NE(classic.find("BO_ 385 FEEDBACK_1: 8 DRIVE_1"), std::string::npos);
  EXPECT_EQ(classic.find("Velocity : 64|32"), std::string::npos);  // classic TPDO1 has no velocity
}

// The standard profile's DBC (the log of a standard run decodes with it): its cyclic rows
// are the CiA 402 objects the set-up maps, with no E2E header.
TEST(ProtocolTable, CommittedStandardDbcIsTheGeneratedOne) {
  std::string committed, err;
  ASSERT_TRUE(read_file(pvg::test::data_path("../../docs/pvg-standard.dbc"), committed, err)) << err;
  const std::string fd = make_dbc(can::BusProfile::fd, 7, can::CyclicProfile::standard);
  EXPECT_EQ(committed, fd) << "regenerate with: pvg dbc --profile standard -o docs/pvg-standard.dbc";
  EXPECT_NE(fd.find("BO_ 512 COMMAND: 32 APP"), std::string::npos) << "7 slots of 4 bytes, FD length 32";
  EXPECT_NE(fd.find("SG_ Controlword_1 : 0|16@1+"), std::string::npos) << "slot 1 at byte 0: no E2E header";
  EXPECT_NE(fd.find("SG_ TorqueActual : 80|16@1-"), std::string::npos) << "0x6077 at bytes 10-11 of TPDO1";
  const std::string classic = make_dbc(can::BusProfile::classic, 7, can::CyclicProfile::standard);
  EXPECT_NE(classic.find("BO_ 385 FEEDBACK_1: 6 DRIVE_1"), std::string::npos);
  EXPECT_NE(classic.find("BO_ 514 COMMAND_2: 4 APP"), std::string::npos);
  EXPECT_NE(classic.find("BO_ 643 VELOCITY_3: 6 DRIVE_3"), std::string::npos);
  int node = 0;
  EXPECT_NE(find_message(0x200, can::BusProfile::fd, 7, node, can::CyclicProfile::standard), nullptr);
  EXPECT_EQ(find_message(0x200, can::BusProfile::fd, 7, node, can::CyclicProfile::standard)->bytes, 0);
}

}  // namespace
}  // namespace pvg::host

namespace pvg::host {
namespace {

std::string doc_section(const std::string& doc, const std::string& name) {
  const std::string begin = "<!-- " + name + ":begin -->\n", end = "<!-- " + name + ":end -->";
  const std::size_t a = doc.find(begin), b = doc.find(end);
  if (a == std::string::npos || b == std::string::npos || b < a) return "(no " + name + " section)";
  return doc.substr(a + begin.size(), b - a - begin.size());
}

TEST(ProtocolTable, TheDocsFrameTableIsTheGeneratedOne) {
  std::string doc, err;
  ASSERT_TRUE(read_file(pvg::test::data_path("../../docs/can-protocol.md"), doc, err)) << err;
  EXPECT_EQ(doc_section(doc, "frame-table"), make_frame_table(7))
      << "regenerate the table in docs/can-protocol.md with: pvg dbc --markdown";
  EXPECT_EQ(doc_section(doc, "standard-frame-table"), make_frame_table(7, can::CyclicProfile::standard))
      << "regenerate the standard table in docs/can-protocol.md with: pvg dbc --profile standard --markdown";
}

TEST(ProtocolTable, TheDocsSecuredFrameTableIsTheGeneratedOne) {
  std::string doc, err;
  ASSERT_TRUE(read_file(pvg::test::data_path("../../docs/can-protocol.md"), doc, err)) << err;
  EXPECT_EQ(doc_section(doc, "secured-frame-table"), make_secured_frame_table())
      << "regenerate the table in docs/can-protocol.md with: pvg dbc --markdown --authenticated";
}

// The authenticated DBC: HOST_COMMAND as the encoder writes it, HOST_FRESHNESS added, the
// rest as the plain DBC.
TEST(ProtocolTable, TheAuthenticatedDbcDescribesTheSecuredFrames) {
  for (const can::BusProfile p : {can::BusProfile::fd, can::BusProfile::classic}) {
    const std::string dbc = make_dbc(p, 7, can::CyclicProfile::pvg_e2e, true);
    const hal::CanFrame cmd = can::encode_secured_host_command(p, 0x12, {can::HostCommandKind::enable, 0, {1, 2, 3, 4}});
    const hal::CanFrame fresh = can::encode_host_freshness(p, 0, {can::SecuredLink::update, 0x00070001u});
    EXPECT_NE(dbc.find("BO_ 1664 HOST_COMMAND: " + std::to_string(cmd.length) + " HOST"), std::string::npos);
    EXPECT_NE(dbc.find("BO_ 1689 HOST_FRESHNESS: " + std::to_string(fresh.length) + " APP"), std::string::npos);
    EXPECT_NE(dbc.find("SG_ Mac : 32|32@1+"), std::string::npos) << "the MAC at bytes 4-7";
    EXPECT_EQ(dbc.find("SG_ Sequence : 8|8"), std::string::npos) << "the plain command's row is replaced";
    int node = 0;
    const can::MessageSpec* m = find_message(can::id::kHostCommand, p, 7, node);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(can::message_length(*m, p, 7), can::kHostCommandBytes) << "the plain table is unchanged";
    EXPECT_EQ(make_dbc(p, 7), make_dbc(p, 7, can::CyclicProfile::pvg_e2e, false));
    const std::string plain = make_dbc(p, 7);
    EXPECT_EQ(plain.find("HOST_FRESHNESS"), std::string::npos);
  }
}

TEST(ProtocolTable, TheFrameTableNamesEveryMessageAndItsLayout) {
  const std::string t = make_frame_table(7);
  for (const can::MessageSpec& m : can::kMessages) EXPECT_NE(t.find(std::string("| ") + m.name + " |"), std::string::npos) << m.name;
  EXPECT_NE(t.find("| 0x200 | COMMAND | app | 32 FD | — |"), std::string::npos) << "2 + 4 · 7 bytes, FD length 32";
  EXPECT_NE(t.find("4–7 Position [counts] (signed)"), std::string::npos);
  EXPECT_NE(t.find("drive n at 2+4(n−1): +0–1 Controlword · +2–3 TargetTorque"), std::string::npos);
  EXPECT_NE(make_frame_table(3).find("| 0x200 | COMMAND | app | 16 FD |"), std::string::npos) << "2 + 4 · 3 → 16";
}

}  // namespace
}  // namespace pvg::host
