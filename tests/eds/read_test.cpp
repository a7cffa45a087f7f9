// The bundled example drives read as their files say, and what the description API gives
// a simulated drive for an (index, sub-index).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "eds_text.hpp"
#include "pvg/eds/read.hpp"
#include "pvg/eds/standard_profile.hpp"
#include "data_dir.hpp"

namespace pvg::eds {
namespace {

const std::string kClassic = pvg::test::data_path("drives/pvg_classic_drive.eds");
const std::string kFd = pvg::test::data_path("drives/pvg_fd_drive.eds");

TEST(EdsBundled, ClassicDriveReadsWithoutErrors) {
  const EdsReadResult r = read_eds_file(kClassic);
  EXPECT_EQ(test::messages(r.errors), std::vector<std::string>{});
  const DriveDescription& d = r.description;
  EXPECT_EQ(d.source, kClassic);
  EXPECT_EQ(d.file.file_name, "pvg_classic_drive.eds");
  EXPECT_EQ(d.file.eds_version, "4.0");
  EXPECT_EQ(d.device.vendor_number, 0u);
  EXPECT_EQ(d.device.product_number, 0x101u);
  EXPECT_EQ(d.device.revision_number, 0x10000u);
  EXPECT_EQ(d.device.bit_rates_kbit, (std::set<unsigned>{125, 250, 500, 1000}));
  EXPECT_EQ(d.device.nr_of_rx_pdo, 1u);
  EXPECT_EQ(d.device.nr_of_tx_pdo, 2u);
  EXPECT_EQ(d.device.granularity, 8u);
  EXPECT_FALSE(d.device.can_fd);
  EXPECT_EQ(d.rated_torque_mnm, 87000u);
  EXPECT_TRUE(d.rpdo_mapping_writable);
  EXPECT_TRUE(d.tpdo_mapping_writable);
  EXPECT_TRUE(mapping_writable(d, 0x1A01));
  EXPECT_EQ(d.find(0x2100), nullptr);  // no E2E objects on the classic drive
  ASSERT_NE(d.find(0x1018), nullptr);
  EXPECT_EQ(d.find(0x1018)->object_type, ObjectType::record);
  EXPECT_EQ(d.find(0x1018)->subs.size(), 5u);
  const EdsSubObject* entry = d.find(0x1A00, 2);
  ASSERT_NE(entry, nullptr);
  EXPECT_EQ(entry->name, "Mapping entry 2");
  EXPECT_EQ(entry->data_type, DataType::unsigned32);
  EXPECT_EQ(entry->access, AccessType::rw);
  EXPECT_EQ(entry->default_value->bits, 0x60640020u);
}

TEST(EdsBundled, FdDriveReadsWithoutErrors) {
  const EdsReadResult r = read_eds_file(kFd);
  EXPECT_EQ(test::messages(r.errors), std::vector<std::string>{});
  const DriveDescription& d = r.description;
  EXPECT_TRUE(d.device.can_fd);
  EXPECT_EQ(d.device.product_number, 0x102u);
  EXPECT_EQ(d.rated_torque_mnm, 87000u);
  EXPECT_TRUE(d.rpdo_mapping_writable);
  EXPECT_TRUE(d.tpdo_mapping_writable);
  EXPECT_EQ(d.device.nr_of_tx_pdo, 2u);
  EXPECT_EQ(object_facts(d, 0x1801, 1, 3).default_bits, 0x80000283u);  // TPDO 2 off: one 12-byte TPDO
  EXPECT_EQ(d.device.dummy_usage, 0xFCu);                               // Dummy0002..Dummy0007
  EXPECT_EQ(d.find(0x1600)->subs.size(), 65u);                          // a slot per node when shared
  for (const std::uint16_t index : {std::uint16_t{0x2100}, std::uint16_t{0x2101}}) {
    const EdsSubObject* e2e = d.find(index, 0);
    ASSERT_NE(e2e, nullptr);
    EXPECT_EQ(e2e->data_type, DataType::unsigned8);
    EXPECT_EQ(e2e->access, AccessType::rw);
    EXPECT_TRUE(e2e->pdo_mappable);
  }
  EXPECT_EQ(d.find(0x608F, 1)->default_value->bits, 1u << 20);
}

TEST(EdsBundled, EachDriveTakesTheProfileItIsFor) {
  const DriveDescription classic = load_eds(kClassic);
  const DriveDescription fd = load_eds(kFd);
  EXPECT_EQ(test::messages(check_standard_profile(classic, {Bus::classic, false, EncoderUnits::counts})),
            std::vector<std::string>{});
  for (bool e2e : {false, true}) {
    for (EncoderUnits units : {EncoderUnits::counts, EncoderUnits::si}) {
      for (bool shared : {false, true}) {
        for (const std::uint8_t node : {std::uint8_t{1}, std::uint8_t{7}, std::uint8_t{15}}) {
          EXPECT_EQ(test::messages(check_standard_profile(fd, {Bus::fd, e2e, units, shared, node})), std::vector<std::string>{})
              << "e2e " << e2e << " si " << (units == EncoderUnits::si) << " shared " << shared << " node " << int{node};
        }
      }
    }
  }
  // Its second TPDO makes it a classic drive too (as pvg's set-up on FD switches it off).
  EXPECT_EQ(test::messages(check_standard_profile(fd, {Bus::classic, true, EncoderUnits::si})), std::vector<std::string>{});
  EXPECT_NO_THROW(require_standard_profile(classic, {}));
}

TEST(EdsBundled, TheFileNamesItself) {
  for (const std::string& path : {kClassic, kFd}) {
    const DriveDescription d = load_eds(path);
    EXPECT_EQ(path.substr(path.rfind('/') + 1), d.file.file_name);
  }
}

TEST(EdsFacts, WhatASimulatedDriveServes) {
  const DriveDescription d = load_eds(kClassic);
  const ObjectFacts emcy = object_facts(d, 0x1014, 0, 5);  // $NODEID+0x80
  EXPECT_TRUE(emcy.exists);
  EXPECT_EQ(emcy.default_bits, 0x85u);
  EXPECT_EQ(emcy.access, AccessType::ro);
  EXPECT_EQ(emcy.size_bytes, 4u);
  EXPECT_EQ(object_facts(d, 0x1800, 1, 127).default_bits, 0x1FFu);

  const ObjectFacts rated = object_facts(d, 0x6076, 0, 1);
  EXPECT_TRUE(rated.has_default);
  EXPECT_EQ(rated.default_bits, 87000u);
  EXPECT_EQ(rated.default_text, "87000");
  EXPECT_EQ(rated.access, AccessType::rw);
  EXPECT_FALSE(rated.pdo_mappable);

  const ObjectFacts torque = object_facts(d, 0x6071, 0, 1);
  EXPECT_EQ(torque.data_type, DataType::integer16);
  EXPECT_EQ(torque.size_bytes, 2u);
  EXPECT_EQ(torque.access, AccessType::rww);
  EXPECT_TRUE(torque.pdo_mappable);
  EXPECT_TRUE(writable(torque.access));

  const ObjectFacts mode = object_facts(d, 0x6060, 0, 1);
  EXPECT_EQ(mode.size_bytes, 1u);
  EXPECT_TRUE(writable(mode.access));
  EXPECT_FALSE(writable(object_facts(d, 0x6041, 0, 1).access));  // a write gets abort 0x06010002

  EXPECT_FALSE(object_facts(d, 0x1234, 0, 1).exists);  // abort 0x06020000
  EXPECT_FALSE(object_facts(d, 0x1018, 9, 1).exists);  // abort 0x06090011
  EXPECT_FALSE(object_facts(d, 0x6076, 1, 1).exists);  // a VAR has sub-index 0 only
}

TEST(EdsFacts, NegativeAndRealDefaultsAsTheirBits) {
  std::string text = test::kMinimal;
  text = test::replaced(text, "3=0x1018\n", "3=0x1018\n\n[OptionalObjects]\nSupportedObjects=2\n1=0x6007\n2=0x6100\n");
  text += "\n[6007]\nParameterName=a\nDataType=0x0003\nAccessType=rw\nDefaultValue=-2\n"
          "\n[6100]\nParameterName=b\nDataType=0x0008\nAccessType=rw\nDefaultValue=1.5\n";
  const EdsReadResult r = read_eds_text(text, "t.eds");
  ASSERT_EQ(test::messages(r.errors), std::vector<std::string>{});
  EXPECT_EQ(object_facts(r.description, 0x6007, 0, 1).default_bits, 0xFFFEu);
  EXPECT_EQ(object_facts(r.description, 0x6100, 0, 1).default_bits, 0x3FC00000u);  // 1.5f
  EXPECT_EQ(object_facts(r.description, 0x6100, 0, 1).size_bytes, 4u);
}

TEST(EdsSyntax, KeysAndSectionsIgnoreCaseAndLineEndsMayBeCrLf) {
  std::string text;
  for (char c : test::kMinimal) text += c == '\n' ? std::string("\r\n") : std::string(1, c);
  text = test::replaced(text, "[DeviceInfo]", "[deviceINFO]");
  text = test::replaced(text, "VendorNumber=", "VENDORNUMBER  =  ");
  text = test::replaced(text, "[1018sub1]", "[1018SUB1]");
  text = test::replaced(text, "AccessType=ro", "accesstype=RO");
  text = test::replaced(text, "[FileInfo]", "; a comment\r\n  ; another, indented\r\n[FileInfo]");
  text = "\xEF\xBB\xBF" + text;  // a byte-order mark
  const EdsReadResult r = read_eds_text(text, "t.eds");
  EXPECT_EQ(test::messages(r.errors), std::vector<std::string>{});
  EXPECT_EQ(r.description.device.vendor_number, 0x1234u);
  EXPECT_NE(r.description.find(0x1018, 1), nullptr);
  EXPECT_EQ(r.description.find(0x1000, 0)->access, AccessType::ro);
}

TEST(EdsSyntax, UnknownSectionsAndKeysAreSkipped) {
  std::string text = test::kMinimal + "\n[Tools]\nItems=0\n\n[1018Name]\nNrOfEntries=0\n";
  text = test::replaced(text, "DataType=0x0007\n", "DataType=0x0007\nObjFlags=0\nDenotation=x\n");
  EXPECT_EQ(test::read_errors(text), std::vector<std::string>{});
}

TEST(EdsFile, AFileThatCannotBeReadIsNamed) {
  const EdsReadResult r = read_eds_file("/nonexistent/drive.eds");
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(to_string(r.errors[0]), "/nonexistent/drive.eds: cannot open: No such file or directory");
  EXPECT_THROW(load_eds("/nonexistent/drive.eds"), EdsError);
  const EdsReadResult folder = read_eds_file(pvg::test::data_dir());
  ASSERT_EQ(folder.errors.size(), 1u);
  EXPECT_NE(folder.errors[0].message.find("a folder"), std::string::npos) << folder.errors[0].message;
}

TEST(EdsFile, EdsErrorListsEveryError) {
  const std::string path = ::testing::TempDir() + "/two_errors.eds";
  {
    std::ofstream out(path);
    out << test::replaced(test::replaced(test::kMinimal, "DataType=0x0005\n", "DataType=0x0030\n"), "AccessType=ro\n",
                          "AccessType=rx\n");
  }
  try {
    (void)load_eds(path);
    FAIL() << "no error";
  } catch (const EdsError& e) {
    ASSERT_EQ(e.diagnostics().size(), 2u);
    EXPECT_EQ(std::string(e.what()), path + ":21: [1000] AccessType: \"rx\" is not an access type (ro, wo, rw, rwr, rww or const)\n" +
                                         path + ":26: [1001] DataType: \"0x0030\" is not a CiA 301 data type\n");
  }
}

}  // namespace
}  // namespace pvg::eds
