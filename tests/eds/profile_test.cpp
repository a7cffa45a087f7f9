// The standard profile's check on the bundled drives with one thing changed at a time:
// each change gets its exact error (file:line [section] key), and every error is reported.
#include <gtest/gtest.h>

#include "eds_text.hpp"
#include "pvg/eds/standard_profile.hpp"
#include "pvg/host/read_file.hpp"
#include "data_dir.hpp"

namespace pvg::eds {
namespace {

std::string bundled(const std::string& name) {
  std::string text, error;
  EXPECT_TRUE(host::read_file(pvg::test::data_path("drives/" + name), text, error)) << error;
  return text;
}

// The line of `key` in [section] (the header's line when key is empty).
int key_line(const std::string& text, const std::string& section, const std::string& key = "") {
  const int header = test::line_of(text, "[" + section + "]");
  if (key.empty()) return header;
  int n = header;
  std::size_t pos = 0;
  for (int i = 1; i < header; ++i) pos = text.find('\n', pos) + 1;
  while ((pos = text.find('\n', pos)) != std::string::npos) {
    ++pos;
    ++n;
    if (text.compare(pos, key.size() + 1, key + "=") == 0) return n;
    if (text.compare(pos, 1, "[") == 0) break;
  }
  ADD_FAILURE() << "no " << key << " in [" << section << "]";
  return 0;
}

// `text` with [section] key set to `value`.
std::string with(std::string text, const std::string& section, const std::string& key, const std::string& value) {
  const int line = key_line(text, section, key);
  std::size_t pos = 0;
  for (int i = 1; i < line; ++i) pos = text.find('\n', pos) + 1;
  const std::size_t end = text.find('\n', pos);
  text.replace(pos, end - pos, key + "=" + value);
  return text;
}

// `text` without [section] (up to the next blank line).
std::string without(std::string text, const std::string& section) {
  const std::size_t at = text.find("[" + section + "]\n");
  EXPECT_NE(at, std::string::npos) << section;
  const std::size_t end = text.find("\n\n", at);
  text.erase(at, end + 2 - at);
  return text;
}

std::vector<std::string> check(const std::string& text, const std::string& file, const ProfileOptions& options) {
  const EdsReadResult r = read_eds_text(text, file);
  EXPECT_EQ(test::messages(r.errors), std::vector<std::string>{}) << "the edited file must still read";
  return test::messages(check_standard_profile(r.description, options));
}

const std::string kClassicName = "pvg_classic_drive.eds";
const std::string kFdName = "pvg_fd_drive.eds";
constexpr ProfileOptions kClassic{Bus::classic, false, EncoderUnits::counts};
constexpr ProfileOptions kFd{Bus::fd, true, EncoderUnits::si};

std::string at(const std::string& text, const std::string& file, const std::string& section, const std::string& key,
               const std::string& message) {
  return file + ":" + std::to_string(key_line(text, section, key)) + ": [" + section + "]" +
         (key.empty() ? ":" : " " + key + ":") + " " + message;
}

TEST(EdsProfile, AClassicDriveIsNoFdDrive) {
  const std::string t = bundled(kClassicName);
  EXPECT_EQ(check(t, kClassicName, {Bus::fd, false, EncoderUnits::counts}),
            std::vector<std::string>{at(t, kClassicName, "DeviceInfo", "",
                                        "not a CAN FD drive (no [PvgDeviceInfo] CanFd=1); the FD profile needs one")});
  const std::string off = with(bundled(kFdName), "PvgDeviceInfo", "CanFd", "0");
  EXPECT_EQ(check(off, kFdName, kFd),
            std::vector<std::string>{at(off, kFdName, "PvgDeviceInfo", "CanFd", "0: the FD profile needs a CAN FD drive")});
}

TEST(EdsProfile, AClassicDriveTakesNoSharedRpdo) {
  // Node 7's slot of the shared command frame: 6 dummy entries, the E2E header and the
  // command, 10 entries; the classic drive maps 8 and no dummies.
  std::string t = bundled(kClassicName);
  t = test::replaced(t, "[DummyUsage]\n", "[PvgDeviceInfo]\nCanFd=1\n\n[DummyUsage]\n");
  EXPECT_EQ(check(t, kClassicName, {Bus::fd, true, EncoderUnits::counts, true, 7}),
            (std::vector<std::string>{
                at(t, kClassicName, "DummyUsage", "Dummy0007",
                   "0: the shared RPDO maps 32-bit dummy entries (UNSIGNED32) (CiA 301 dummy mapping)"),
                at(t, kClassicName, "1600", "", "no sub-index 9 [1600sub9]: the standard profile needs RPDO 1 mapping entry 9"),
                at(t, kClassicName, "1600", "", "no sub-index 10 [1600subA]: the standard profile needs RPDO 1 mapping entry 10"),
                at(t, kClassicName, "1600sub0", "HighLimit", "8: the standard profile maps 10 entries"),
                "pvg_classic_drive.eds: [2101]: missing: the standard profile needs pvg E2E CRC",
                "pvg_classic_drive.eds: [2100]: missing: the standard profile needs pvg E2E counter"}));
  // Node 1 has no dummy slot; per-drive RPDOs none at all.
  EXPECT_EQ(check(t, kClassicName, {Bus::fd, false, EncoderUnits::counts, true, 1}), std::vector<std::string>{});
  EXPECT_EQ(check(t, kClassicName, {Bus::fd, false, EncoderUnits::counts, false, 7}), std::vector<std::string>{});
}

TEST(EdsProfile, ASharedRpdoNeedsDummyMapping) {
  const std::string t = with(bundled(kFdName), "DummyUsage", "Dummy0007", "0");
  EXPECT_EQ(check(t, kFdName, {Bus::fd, false, EncoderUnits::counts, true, 2}),
            std::vector<std::string>{at(t, kFdName, "DummyUsage", "Dummy0007",
                                        "0: the shared RPDO maps 32-bit dummy entries (UNSIGNED32) (CiA 301 dummy mapping)")});
}

TEST(EdsProfile, E2eAndSiUnitsNeedTheirObjects) {
  EXPECT_EQ(check(bundled(kClassicName), kClassicName, {Bus::classic, true, EncoderUnits::si}),
            (std::vector<std::string>{
                "pvg_classic_drive.eds: [2101]: missing: the standard profile needs pvg E2E CRC",
                "pvg_classic_drive.eds: [2100]: missing: the standard profile needs pvg E2E counter",
                "pvg_classic_drive.eds: [608F]: missing: the standard profile needs position encoder resolution: encoder increments",
                "pvg_classic_drive.eds: [6091]: missing: the standard profile needs gear ratio: motor revolutions"}));
}

struct Change {
  const char* what;
  std::string text;
  ProfileOptions options;
  std::vector<std::string> errors;
};

std::vector<Change> changes() {
  const std::string c = bundled(kClassicName);
  const std::string f = bundled(kFdName);
  const std::string& cn = kClassicName;
  std::vector<Change> out;
  const auto add = [&](const char* what, std::string text, ProfileOptions o, const std::string& section,
                       const std::string& key, const std::string& message) {
    std::string expected = at(text, o.bus == Bus::fd ? kFdName : cn, section, key, message);
    out.push_back({what, std::move(text), o, {std::move(expected)}});
  };
  std::string t;
  t = with(c, "6076", "DataType", "0x0006");
  t = with(t, "6076", "DefaultValue", "8700");
  add("rated torque of the wrong type", t, kClassic, "6076", "DataType",
      "0x0006 UNSIGNED16; rated torque [mN m] is 0x0007 UNSIGNED32");
  add("an RPDO mapping entry read-only", with(c, "1600sub1", "AccessType", "ro"), kClassic, "1600sub1", "AccessType",
      "ro: the standard profile writes it by SDO, so it must be wo, rw, rwr or rww");
  add("a TPDO COB-ID read-only", with(c, "1801sub1", "AccessType", "const"), kClassic, "1801sub1", "AccessType",
      "const: the standard profile writes it by SDO, so it must be wo, rw, rwr or rww");
  add("the transmission type of the wrong type", with(c, "1400sub2", "DataType", "0x0006"), kClassic, "1400sub2", "DataType",
      "0x0006 UNSIGNED16; RPDO 1 transmission type is 0x0005 UNSIGNED8");
  add("target torque not mappable", with(c, "6071", "PDOMapping", "0"), kClassic, "6071", "PDOMapping",
      "0: the standard profile maps target torque into a PDO, so it must be 1");
  add("statusword write-only", with(c, "6041", "AccessType", "wo"), kClassic, "6041", "AccessType",
      "wo: the standard profile maps it into a TPDO, so it must be ro, rw or rwr");
  add("controlword for process input only", with(c, "6040", "AccessType", "rwr"), kClassic, "6040", "AccessType",
      "rwr: the standard profile maps it into the RPDO, so it must be wo, rw or rww");
  add("the mode of operation read-only", with(c, "6060", "AccessType", "ro"), kClassic, "6060", "AccessType",
      "ro: the standard profile writes it by SDO, so it must be wo, rw, rwr or rww");
  add("the heartbeat of the wrong type", with(c, "1017", "DataType", "0x0007"), kClassic, "1017", "DataType",
      "0x0007 UNSIGNED32; producer heartbeat time [ms] is 0x0006 UNSIGNED16");
  add("no CiA 402 device", with(c, "1000", "DefaultValue", "0x00020191"), kClassic, "1000", "DefaultValue",
      "0x00020191 is not a CiA 402 drive (low word 0x0192)");
  add("no cyclic synchronous torque", with(c, "6502", "DefaultValue", "0x00000080"), kClassic, "6502", "DefaultValue",
      "0x00000080: supported drive modes without cyclic synchronous torque (bit 9)");
  add("no 1 Mbit/s", with(c, "DeviceInfo", "BaudRate_1000", "0"), kClassic, "DeviceInfo", "BaudRate_1000",
      "not 1: the pvg bus runs at 1 Mbit/s");
  add("a coarse mapping granularity", with(c, "DeviceInfo", "Granularity", "16"), kClassic, "DeviceInfo", "Granularity",
      "16: the standard profile maps 8-, 16- and 32-bit objects, so it must be 1..8");
  t = with(with(c, "1600sub0", "HighLimit", "1"), "1600sub0", "DefaultValue", "1");
  add("an RPDO that maps one entry", t, kClassic, "1600sub0", "HighLimit", "1: the standard profile maps 2 entries");
  t = with(without(c, "1018sub2"), "1018", "SubNumber", "4");
  add("no product code", t, kClassic, "1018", "",
      "no sub-index 2 [1018sub2]: the standard profile needs identity: product code");
  t = without(c, "1A01sub2");
  for (int sub = 3; sub <= 8; ++sub) t = without(t, "1A01sub" + std::to_string(sub));
  t = with(with(t, "1A01", "SubNumber", "2"), "1A01sub0", "DefaultValue", "1");
  add("a TPDO with one mapping entry", t, kClassic, "1A01", "",
      "no sub-index 2 [1A01sub2]: the standard profile needs TPDO 2 mapping entry 2");
  add("the E2E CRC only for the drive's own frames", with(f, "2101", "AccessType", "ro"), kFd, "2101", "AccessType",
      "ro: the standard profile maps it into the RPDO and the TPDOs, so it must be rw");
  // 0x1008 is optional (a drive without it is fine), but a name the app cannot read is not.
  add("the device name write-only", with(f, "1008", "AccessType", "wo"), kFd, "1008", "AccessType",
      "wo: the standard profile reads it by SDO, so it must be ro, rw, rwr, rww or const");
  add("the device name of the wrong type", with(f, "1008", "DataType", "0x000A"), kFd, "1008", "DataType",
      "0x000A OCTET_STRING; manufacturer device name is 0x0009 VISIBLE_STRING");
  add("the gear ratio of the wrong type", with(f, "6091sub2", "DataType", "0x0004"), kFd, "6091sub2", "DataType",
      "0x0004 INTEGER32; gear ratio: shaft revolutions is 0x0007 UNSIGNED32");
  return out;
}

TEST(EdsProfile, EachChangeGetsItsError) {
  for (const Change& c : changes()) {
    EXPECT_EQ(check(c.text, c.options.bus == Bus::fd ? kFdName : kClassicName, c.options), c.errors) << c.what;
  }
}

TEST(EdsProfile, ADriveWithoutADeviceNameRunsTheProfile) {
  std::string t = without(bundled(kFdName), "1008");
  // The object list without 0x1008: its place takes the last entry.
  ASSERT_EQ(key_line(t, "OptionalObjects", "3"), key_line(t, "OptionalObjects") + 4) << "0x1008 is entry 3";
  t = with(with(t, "OptionalObjects", "3", "0x6502"), "OptionalObjects", "SupportedObjects", "25");
  const std::size_t last = t.find("\n26=0x6502\n");
  ASSERT_NE(last, std::string::npos);
  t.erase(last, 11);
  EXPECT_EQ(check(t, kFdName, kFd), std::vector<std::string>{});
}

TEST(EdsProfile, AReadOnlyMappingIsNotWritable) {
  const EdsReadResult r = read_eds_text(with(bundled(kClassicName), "1A00sub0", "AccessType", "ro"), kClassicName);
  EXPECT_TRUE(r.description.rpdo_mapping_writable);
  EXPECT_FALSE(r.description.tpdo_mapping_writable);
}

TEST(EdsProfile, EveryErrorOfADriveIsReportedInFileOrder) {
  std::string t = bundled(kClassicName);
  t = with(t, "6071", "PDOMapping", "0");
  t = with(t, "1000", "DefaultValue", "0x00000191");
  t = with(t, "1A00sub1", "AccessType", "ro");
  t = without(t, "6072");
  t = test::replaced(t, "=0x6072\n", "=0x6073\n");  // keep the list true to the sections
  t += "\n[6073]\nParameterName=Max current\nDataType=0x0006\nAccessType=rw\n";
  const auto expected = std::vector<std::string>{
      at(t, kClassicName, "1000", "DefaultValue", "0x00000191 is not a CiA 402 drive (low word 0x0192)"),
      at(t, kClassicName, "1A00sub1", "AccessType", "ro: the standard profile writes it by SDO, so it must be wo, rw, rwr or rww"),
      at(t, kClassicName, "6071", "PDOMapping", "0: the standard profile maps target torque into a PDO, so it must be 1"),
      "pvg_classic_drive.eds: [6072]: missing: the standard profile needs max torque [per mille of rated torque]",
  };
  EXPECT_EQ(check(t, kClassicName, kClassic), expected);
  const DriveDescription d = read_eds_text(t, kClassicName).description;
  try {
    require_standard_profile(d, kClassic);
    FAIL() << "no error";
  } catch (const EdsError& e) {
    EXPECT_EQ(test::messages(e.diagnostics()), expected);
  }
}

TEST(EdsProfile, OnlyPvgsNodes) {
  const DriveDescription d = read_eds_text(bundled(kFdName), kFdName).description;
  for (const std::uint8_t node : {std::uint8_t{0}, std::uint8_t{16}, std::uint8_t{127}}) {
    EXPECT_THROW((void)check_standard_profile(d, {Bus::fd, true, EncoderUnits::counts, true, node}), std::invalid_argument);
  }
}

TEST(EdsProfile, RequirementsFollowTheOptions) {
  const auto count = [](const ProfileOptions& o, std::uint16_t index) {
    int n = 0;
    for (const Requirement& r : standard_profile_requirements(o)) n += r.index == index ? 1 : 0;
    return n;
  };
  EXPECT_EQ(count(kClassic, 0x1600), 3);  // sub 0 and two entries
  EXPECT_EQ(count(kClassic, 0x1A01), 3);
  EXPECT_EQ(count({Bus::fd, false, EncoderUnits::counts}, 0x1A00), 5);
  EXPECT_EQ(count({Bus::fd, false, EncoderUnits::counts}, 0x1A01), 0);
  EXPECT_EQ(count(kFd, 0x1A00), 7);  // + the E2E header
  EXPECT_EQ(count(kFd, 0x608F), 2);
  EXPECT_EQ(count(kClassic, 0x2100), 0);
  EXPECT_EQ(count({Bus::fd, true, EncoderUnits::counts, true, 7}, 0x1600), 11);  // sub 0, 6 dummies, header, command
  EXPECT_EQ(count({Bus::fd, true, EncoderUnits::counts, true, 7}, 0x0007), 1);   // the dummy: UNSIGNED32
  EXPECT_EQ(count({Bus::fd, true, EncoderUnits::counts, false, 7}, 0x0007), 0);
  // The set-up switches TPDO2 off but takes "no such object" for done: not required.
  EXPECT_EQ(count({Bus::fd, false, EncoderUnits::counts}, 0x1801), 0);
  EXPECT_EQ(count(kClassic, 0x1018), 2);                                 // vendor and product code read
}

}  // namespace
}  // namespace pvg::eds
