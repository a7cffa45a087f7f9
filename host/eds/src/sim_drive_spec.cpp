#include "pvg/eds/sim_drive_spec.hpp"

#include <vector>

namespace pvg::eds {
namespace {

host::ObjectAccess access_of(AccessType a) {
  switch (a) {
    case AccessType::ro: return host::ObjectAccess::ro;
    case AccessType::wo: return host::ObjectAccess::wo;
    case AccessType::const_: return host::ObjectAccess::constant;
    case AccessType::rw:
    case AccessType::rwr:
    case AccessType::rww: return host::ObjectAccess::rw;
  }
  return host::ObjectAccess::ro;
}

}  // namespace

SimDriveSpec sim_drive_spec(const DriveDescription& drive, std::uint8_t node) {
  std::vector<host::DriveObject> objects;
  for (const auto& [index, object] : drive.objects) {
    for (const auto& [sub, entry] : object.subs) {
      const ObjectFacts f = object_facts(drive, index, sub, node);
      if (!f.exists) continue;
      if (f.data_type == DataType::visible_string) {
        // The device name 0x1008 reads as the product's name when the EDS gives no default.
        const bool name = index == 0x1008 && sub == 0 && !f.has_default;
        objects.push_back({{index, sub}, 0, access_of(f.access), false, name ? drive.device.product_name : f.default_text});
        continue;
      }
      if (f.size_bytes != 1 && f.size_bytes != 2 && f.size_bytes != 4) continue;
      objects.push_back({{index, sub}, static_cast<std::uint8_t>(f.size_bytes), access_of(f.access), f.pdo_mappable});
    }
  }
  SimDriveSpec spec;
  const bool dummy_u32 = (drive.device.dummy_usage & (1u << 7)) != 0;
  spec.objects = std::make_shared<const host::DriveObjects>(std::move(objects), drive.source, dummy_u32);
  spec.vendor_id = drive.device.vendor_number;
  spec.product_code = drive.device.product_number;
  spec.revision = drive.device.revision_number;
  spec.rated_torque_mnm = drive.rated_torque_mnm;
  spec.can_fd = drive.device.can_fd;
  return spec;
}

}  // namespace pvg::eds
