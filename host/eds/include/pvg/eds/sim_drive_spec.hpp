// A simulated drive that behaves as an EDS describes it (`pvg drives --eds`, `pvg sim`):
// the objects its SDO server has, with their access and mappability, its identity 0x1018
// and its rated torque 0x6076, from the drive's description.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "pvg/eds/description.hpp"
#include "pvg/host/drive_objects.hpp"

namespace pvg::eds {

struct SimDriveSpec {
  std::shared_ptr<const host::DriveObjects> objects;
  std::uint32_t vendor_id = 0, product_code = 0, revision = 0;  // [DeviceInfo] = 0x1018:1..3
  std::optional<std::uint32_t> rated_torque_mnm;                // 0x6076's default, if the EDS has one
  bool can_fd = false;
};

// Every sub-object of the description with a fixed SDO size of 1, 2 or 4 bytes, and every
// VISIBLE_STRING with its DefaultValue (0x1008 without one: [DeviceInfo] ProductName),
// becomes an object of the catalog (rwr/rww as rw, const as constant); other types are
// left out; dummy mapping as [DummyUsage] allows data type 0x0007.
SimDriveSpec sim_drive_spec(const DriveDescription& drive, std::uint8_t node);

}  // namespace pvg::eds
