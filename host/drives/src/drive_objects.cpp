#include "pvg/host/drive_objects.hpp"

namespace pvg::host {

DriveObjects DriveObjects::builtin() {
  using A = ObjectAccess;
  std::vector<DriveObject> o = {
      {{0x1000, 0}, 4, A::ro, false},  // device type
      {{0x1001, 0}, 1, A::ro, false},  // error register
      {{0x1006, 0}, 4, A::rw, false},  // communication cycle period [µs]
      {{0x1008, 0}, 0, A::constant, false, "pvg simulated CST drive"},  // device name
      {{0x1017, 0}, 2, A::rw, false},  // producer heartbeat [ms]
      {{0x1018, 0}, 1, A::constant, false},
      {{0x1018, 1}, 4, A::ro, false},  // vendor
      {{0x1018, 2}, 4, A::ro, false},  // product
      {{0x1018, 3}, 4, A::ro, false},  // revision
      {{0x1018, 4}, 4, A::ro, false},  // serial
      {{0x2100, 0}, 1, A::rw, true},   // pvg E2E counter
      {{0x2101, 0}, 1, A::rw, true},   // pvg E2E CRC
      {{0x6007, 0}, 2, A::rw, false},  // abort connection option
      {{0x6040, 0}, 2, A::rw, true},   // controlword
      {{0x6041, 0}, 2, A::ro, true},   // statusword
      {{0x6060, 0}, 1, A::rw, false},  // modes of operation
      {{0x6061, 0}, 1, A::ro, false},  // modes display
      {{0x6064, 0}, 4, A::ro, true},   // position actual
      {{0x606C, 0}, 4, A::ro, true},   // velocity actual
      {{0x6071, 0}, 2, A::rw, true},   // target torque
      {{0x6072, 0}, 2, A::rw, false},  // max torque
      {{0x6076, 0}, 4, A::ro, false},  // rated torque
      {{0x6077, 0}, 2, A::ro, true},   // torque actual
      {{0x608F, 0}, 1, A::constant, false},
      {{0x608F, 1}, 4, A::rw, false},  // position encoder resolution: increments
      {{0x608F, 2}, 4, A::rw, false},  //   per motor revolutions
      {{0x6091, 0}, 1, A::constant, false},
      {{0x6091, 1}, 4, A::rw, false},  // gear ratio: motor revolutions
      {{0x6091, 2}, 4, A::rw, false},  //   per shaft revolutions
  };
  // RPDO1, TPDO1, TPDO2: communication (COB-ID, transmission type; RPDO event timer) and
  // mapping (count + 8 entries).
  for (const std::uint16_t comm : {std::uint16_t{0x1400}, std::uint16_t{0x1800}, std::uint16_t{0x1801}}) {
    o.push_back({{comm, 0}, 1, A::constant, false});
    o.push_back({{comm, 1}, 4, A::rw, false});
    o.push_back({{comm, 2}, 1, A::rw, false});
    if (comm == 0x1400) o.push_back({{comm, 5}, 2, A::rw, false});
    const auto map = static_cast<std::uint16_t>(comm + 0x200);
    o.push_back({{map, 0}, 1, A::rw, false});
    const std::uint8_t entries = comm == 0x1400 ? 64 : 8;  // a shared RPDO maps a slot per node
    for (std::uint8_t s = 1; s <= entries; ++s) o.push_back({{map, s}, 4, A::rw, false});
  }
  return DriveObjects(std::move(o));
}

const DriveObject* DriveObjects::find(can::SdoAddress a) const {
  for (const DriveObject& o : objects_) {
    if (o.address == a) return &o;
  }
  return nullptr;
}

bool DriveObjects::has_index(std::uint16_t index) const {
  for (const DriveObject& o : objects_) {
    if (o.address.index == index) return true;
  }
  return false;
}

std::uint32_t DriveObjects::check_write(can::SdoAddress a, std::uint8_t size) const {
  const DriveObject* o = find(a);
  if (o == nullptr) return has_index(a.index) ? can::sdo_abort::kNoSubindex : can::sdo_abort::kNoObject;
  if (o->access == ObjectAccess::ro || o->access == ObjectAccess::constant) return can::sdo_abort::kReadOnly;
  if (o->size != 0 && o->size != size) return can::sdo_abort::kLengthMismatch;
  return 0;
}

std::uint32_t DriveObjects::check_read(can::SdoAddress a) const {
  const DriveObject* o = find(a);
  if (o == nullptr) return has_index(a.index) ? can::sdo_abort::kNoSubindex : can::sdo_abort::kNoObject;
  if (o->access == ObjectAccess::wo) return can::sdo_abort::kWriteOnly;
  return 0;
}

}  // namespace pvg::host
