// Which objects a simulated drive has, how they may be accessed and whether they can be
// mapped into a PDO: the part of a drive's EDS (CiA 306) that decides how its SDO server
// answers. The built-in catalog is that of a minimal CiA 402 cyclic-synchronous-torque
// drive (close to host/data/drives/pvg_fd_drive.eds); a catalog read from an EDS file
// replaces it (`pvg drives --eds`, eds/sim_drive_spec.hpp; `pvg sim` uses the bundled FD one).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pvg/can/sdo.hpp"

namespace pvg::host {

enum class ObjectAccess : std::uint8_t { ro, wo, rw, constant };

struct DriveObject {
  can::SdoAddress address{};
  std::uint8_t size = 0;  // [bytes] of its data type (1, 2 or 4; 0 for a VISIBLE_STRING)
  ObjectAccess access = ObjectAccess::rw;
  bool mappable = false;  // may appear in a PDO mapping (EDS PDOMapping=1)
  std::string text{};     // a VISIBLE_STRING's value (0x1008: the EDS's DefaultValue or ProductName)
};

class DriveObjects {
 public:
  DriveObjects() = default;
  explicit DriveObjects(std::vector<DriveObject> objects, std::string source = "built-in", bool dummy_mapping = true)
      : objects_(std::move(objects)), source_(std::move(source)), dummy_mapping_(dummy_mapping) {}

  // The minimal CST drive: communication objects of CiA 301 (0x1000, 0x1001, 0x1006,
  // 0x1008 device name, 0x1017, 0x1018, RPDO1 with up to 64 mapping entries, TPDO1/2 with 8), dummy mapping, the CiA 402 objects of the profile, and pvg's
  // E2E objects 0x2100/0x2101 (which pvg's simulated drives always have).
  static DriveObjects builtin();

  const DriveObject* find(can::SdoAddress a) const;
  bool has_index(std::uint16_t index) const;
  const std::vector<DriveObject>& objects() const { return objects_; }
  const std::string& source() const { return source_; }
  // Dummy entries (data types 0x0002..0x0007) accepted in an RPDO mapping (EDS [DummyUsage]).
  bool dummy_mapping() const { return dummy_mapping_; }

  // The SDO abort code a write / read of `a` with `size` bytes gets from the catalog
  // alone (0: the catalog allows it): no object 0x06020000, no subindex 0x06090011,
  // read-only 0x06010002, write-only 0x06010001, wrong length 0x06070010 (a string takes
  // any length).
  std::uint32_t check_write(can::SdoAddress a, std::uint8_t size) const;
  std::uint32_t check_read(can::SdoAddress a) const;

 private:
  std::vector<DriveObject> objects_;
  std::string source_ = "built-in";
  bool dummy_mapping_ = true;
};

}  // namespace pvg::host
