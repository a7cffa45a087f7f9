#include "pvg/eds/standard_profile.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "pvg/app/drive_setup.hpp"
#include "pvg/can/standard_pdo.hpp"

namespace pvg::eds {
namespace {

std::string hex(std::uint32_t v, int digits) {
  char s[16];
  std::snprintf(s, sizeof s, "0x%0*X", digits, static_cast<unsigned>(v));
  return s;
}

std::string section_of(std::uint16_t index) { return hex(index, 4).substr(2); }

bool in(std::uint16_t index, std::uint16_t first, std::uint16_t last) { return index >= first && index <= last; }
bool rpdo_mapping(std::uint16_t index) { return in(index, 0x1600, 0x17FF); }
bool tpdo_mapping(std::uint16_t index) { return in(index, 0x1A00, 0x1BFF); }

// What CiA 301 / CiA 402 (and pvg, for 0x2100/0x2101) define an object the profile
// touches as.
struct Known {
  DataType type;
  std::string what;
};

std::optional<Known> known(std::uint16_t index, std::uint8_t sub) {
  using T = DataType;
  struct Row {
    std::uint16_t index;
    std::uint8_t sub;
    T type;
    const char* what;
  };
  static constexpr Row kRows[] = {
      {0x1000, 0, T::unsigned32, "device type (CiA 402: 0x....0192)"},
      {0x1001, 0, T::unsigned8, "error register"},
      {0x1006, 0, T::unsigned32, "communication cycle period [us]"},
      {0x1008, 0, T::visible_string, "manufacturer device name"},
      {0x1017, 0, T::unsigned16, "producer heartbeat time [ms]"},
      {0x1018, 1, T::unsigned32, "identity: vendor-ID"},
      {0x1018, 2, T::unsigned32, "identity: product code"},
      {0x1018, 3, T::unsigned32, "identity: revision number"},
      {0x1018, 4, T::unsigned32, "identity: serial number"},
      {0x2100, 0, T::unsigned8, "pvg E2E counter"},
      {0x2101, 0, T::unsigned8, "pvg E2E CRC"},
      {0x6007, 0, T::integer16, "abort connection option code"},
      {0x6040, 0, T::unsigned16, "controlword"},
      {0x6041, 0, T::unsigned16, "statusword"},
      {0x6060, 0, T::integer8, "modes of operation (10: cyclic synchronous torque)"},
      {0x6061, 0, T::integer8, "modes of operation display"},
      {0x6064, 0, T::integer32, "position actual value"},
      {0x606C, 0, T::integer32, "velocity actual value"},
      {0x6071, 0, T::integer16, "target torque"},
      {0x6072, 0, T::unsigned16, "max torque [per mille of rated torque]"},
      {0x6076, 0, T::unsigned32, "rated torque [mN m]"},
      {0x6077, 0, T::integer16, "torque actual value"},
      {0x608F, 1, T::unsigned32, "position encoder resolution: encoder increments"},
      {0x608F, 2, T::unsigned32, "position encoder resolution: motor revolutions"},
      {0x6091, 1, T::unsigned32, "gear ratio: motor revolutions"},
      {0x6091, 2, T::unsigned32, "gear ratio: shaft revolutions"},
  };
  for (const Row& r : kRows) {
    if (r.index == index && r.sub == sub) return Known{r.type, r.what};
  }
  const bool rpdo_comm = in(index, 0x1400, 0x15FF), tpdo_comm = in(index, 0x1800, 0x19FF);
  const std::string pdo = std::string(rpdo_comm || rpdo_mapping(index) ? "RPDO " : "TPDO ") +
                          std::to_string((index & 0x1FFu) + 1u);
  if (rpdo_comm || tpdo_comm) {
    if (sub == 1) return Known{T::unsigned32, pdo + " COB-ID"};
    if (sub == 2) return Known{T::unsigned8, pdo + " transmission type"};
    if (sub == 3) return Known{T::unsigned16, pdo + " inhibit time"};
    if (sub == 5) return Known{T::unsigned16, pdo + " event timer [ms]"};
  }
  if (rpdo_mapping(index) || tpdo_mapping(index)) {
    if (sub == 0) return Known{T::unsigned8, pdo + " mapping: number of entries"};
    return Known{T::unsigned32, pdo + " mapping entry " + std::to_string(sub)};
  }
  return std::nullopt;
}

Requirement requirement(std::uint16_t index, std::uint8_t sub, Use use, unsigned size_bytes) {
  Requirement r{index, sub, std::nullopt, size_bytes, use, ""};
  if (const auto k = known(index, sub)) {
    r.data_type = k->type;
    r.what = k->what;
  } else {
    r.what = "object " + hex(index, 4) + ":" + std::to_string(sub);
  }
  return r;
}

std::string_view use_text(Use use) {
  switch (use) {
    case Use::read: return "reads it by SDO, so it must be ro, rw, rwr, rww or const";
    case Use::write: return "writes it by SDO, so it must be wo, rw, rwr or rww";
    case Use::rpdo: return "maps it into the RPDO, so it must be wo, rw or rww";
    case Use::tpdo: return "maps it into a TPDO, so it must be ro, rw or rwr";
    case Use::rpdo_and_tpdo: return "maps it into the RPDO and the TPDOs, so it must be rw";
    case Use::dummy: return "";
  }
  return "";
}

bool access_fits(AccessType a, Use use) {
  switch (use) {
    case Use::read: return readable(a);
    case Use::write: return writable(a);
    case Use::rpdo: return rpdo_mappable_access(a);
    case Use::tpdo: return tpdo_mappable_access(a);
    case Use::rpdo_and_tpdo: return a == AccessType::rw;
    case Use::dummy: return true;
  }
  return false;
}

bool is_mapped(Use use) { return use == Use::rpdo || use == Use::tpdo || use == Use::rpdo_and_tpdo; }

class Checker {
 public:
  Checker(const DriveDescription& d, std::vector<Diagnostic>& out) : d_(d), out_(out) {}

  void error(int line, std::string section, std::string key, std::string message) {
    out_.push_back({d_.source, line, std::move(section), std::move(key), std::move(message)});
  }

  void check(const Requirement& r) {
    if (r.use == Use::dummy) return check_dummy(r);
    const EdsSubObject* v = entry(r);
    if (v == nullptr) return;
    if (r.data_type && v->data_type != *r.data_type) {
      error(v->lines.data_type, v->section, "DataType",
            describe_data_type(static_cast<std::uint32_t>(v->data_type)) + "; " + r.what + " is " +
                describe_data_type(static_cast<std::uint32_t>(*r.data_type)));
    } else if (!r.data_type && r.size_bytes != 0 && size_bytes(v->data_type) != r.size_bytes) {
      error(v->lines.data_type, v->section, "DataType",
            describe_data_type(static_cast<std::uint32_t>(v->data_type)) + "; the standard profile " +
                (is_mapped(r.use) ? "maps " : "writes ") + std::to_string(r.size_bytes) + " bytes of " + r.what);
    }
    if (!access_fits(v->access, r.use)) {
      error(v->lines.access_type, v->section, "AccessType",
            std::string(name(v->access)) + ": the standard profile " + std::string(use_text(r.use)));
    }
    if (is_mapped(r.use) && !v->pdo_mappable) {
      error(v->lines.pdo_mapping != 0 ? v->lines.pdo_mapping : v->lines.section, v->section, "PDOMapping",
            (v->lines.pdo_mapping != 0 ? "0" : "missing (0)") + std::string(": the standard profile maps ") + r.what +
                " into a PDO, so it must be 1");
    }
  }

 private:
  // The requirement's entry, or a diagnostic saying it is missing.
  const EdsSubObject* entry(const Requirement& r) {
    const EdsObject* object = d_.find(r.index);
    if (object == nullptr) {
      if (std::find(missing_.begin(), missing_.end(), r.index) != missing_.end()) return nullptr;  // said once
      missing_.push_back(r.index);
      error(0, section_of(r.index), "", "missing: the standard profile needs " + r.what);
      return nullptr;
    }
    const auto it = object->subs.find(r.sub);
    if (it != object->subs.end()) return &it->second;
    if (has_sub_objects(object->object_type)) {
      error(object->line, object->section, "",
            "no sub-index " + std::to_string(r.sub) + " [" + section_of(r.index) + "sub" + hex(r.sub, 1).substr(2) +
                "]: the standard profile needs " + r.what);
    } else {
      error(object->line, object->section, "",
            "a " + std::string(name(object->object_type)) + "; the standard profile needs sub-index " +
                std::to_string(r.sub) + " (" + r.what + ") of an ARRAY or RECORD");
    }
    return nullptr;
  }

  void check_dummy(const Requirement& r) {
    const DeviceInfo& dev = d_.device;
    if ((dev.dummy_usage >> r.index) & 1u) return;
    const std::string key = "Dummy000" + std::to_string(r.index);
    const std::string why = ": the shared RPDO maps " + r.what + " (CiA 301 dummy mapping)";
    if (const auto it = dev.dummy_lines.find(to_lower_ascii(key)); it != dev.dummy_lines.end()) {
      error(it->second, "DummyUsage", key, "0" + why);
    } else {
      error(dev.dummy_usage_line, "DummyUsage", key, "missing (0)" + why);
    }
  }

  static std::string to_lower_ascii(std::string s) {
    for (char& c : s) c = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    return s;
  }

  const DriveDescription& d_;
  std::vector<Diagnostic>& out_;
  std::vector<std::uint16_t> missing_;  // objects already reported missing
};

std::optional<std::uint64_t> known_default(const EdsSubObject* v) {
  if (v == nullptr || !v->default_value || !v->default_value->bits || v->default_value->node_relative) return std::nullopt;
  return v->default_value->bits;
}

// The core's set-up of this drive in the standard profile.
app::DriveSetup setup_for(const ProfileOptions& o) {
  app::DriveSetupValues values;
  values.cyclic = can::CyclicProfile::standard;
  values.layout = {o.bus, o.e2e, o.bus == Bus::fd && o.shared_command};
  values.si_units = o.encoder == EncoderUnits::si;  // the set-up writes 0x608F and 0x6091
  values.encoder_increments = 1 << 20;
  if (o.node < 1 || o.node > can::kMaxDrives) {
    throw std::invalid_argument("drive node " + std::to_string(o.node) + " outside pvg's nodes 1.." +
                                std::to_string(can::kMaxDrives));
  }
  app::DriveSetup setup;
  setup.start(o.node, values, 20'000);
  return setup;
}

}  // namespace

std::vector<Requirement> standard_profile_requirements(const ProfileOptions& o) {
  std::vector<Requirement> out;
  const auto add = [&](Requirement r) {
    const bool mapped = r.use == Use::rpdo || r.use == Use::tpdo;
    for (Requirement& seen : out) {
      if (!mapped || seen.index != r.index || seen.sub != r.sub || !is_mapped(seen.use)) continue;
      if (seen.use == r.use || seen.use == Use::rpdo_and_tpdo) return;
      seen.use = Use::rpdo_and_tpdo;  // mapped in both directions (the E2E header)
      return;
    }
    for (const Requirement& seen : out) {
      if (seen.index == r.index && seen.sub == r.sub && seen.use == r.use) return;  // written twice (PDO off/on)
    }
    out.push_back(std::move(r));
  };
  const app::DriveSetup setup = setup_for(o);
  for (int k = 0; k < setup.step_count(); ++k) {
    const app::SetupStep& s = setup.step(k);
    if (s.optional) continue;  // the app skips it on a drive without the object
    add(requirement(s.address.index, s.address.subindex, s.upload ? Use::read : Use::write, s.upload ? 0u : s.size));
    if (s.upload || s.address.subindex == 0 || !(rpdo_mapping(s.address.index) || tpdo_mapping(s.address.index))) continue;
    // A mapping entry: the object it maps.
    const can::PdoMapEntry e = can::PdoMapEntry::from_raw(s.value);
    if (e.object.index >= 0x0001 && e.object.index <= 0x0007 && e.object.subindex == 0) {
      add(Requirement{e.object.index, 0, data_type_from_code(e.object.index), e.bits / 8u, Use::dummy,
                      std::to_string(e.bits) + "-bit dummy entries (" +
                          describe_data_type(e.object.index).substr(7) + ")"});
      continue;
    }
    add(requirement(e.object.index, e.object.subindex, rpdo_mapping(s.address.index) ? Use::rpdo : Use::tpdo, e.bits / 8u));
  }
  return out;
}

std::vector<Diagnostic> check_standard_profile(const DriveDescription& d, const ProfileOptions& o) {
  std::vector<Diagnostic> out;
  Checker c(d, out);
  for (const Requirement& r : standard_profile_requirements(o)) c.check(r);
  // A step the app skips on a drive without the object must still work on one that has it.
  const app::DriveSetup steps = setup_for(o);
  for (int k = 0; k < steps.step_count(); ++k) {
    const app::SetupStep& s = steps.step(k);
    if (!s.optional || d.find(s.address.index, s.address.subindex) == nullptr) continue;
    c.check(requirement(s.address.index, s.address.subindex, s.upload ? Use::read : Use::write, s.upload ? 0u : s.size));
  }

  // The values the profile relies on, where the EDS gives them.
  const EdsSubObject* device_type = d.find(0x1000, 0);
  if (const auto v = known_default(device_type); v && (*v & 0xFFFFu) != 0x0192u) {
    c.error(device_type->lines.default_value, device_type->section, "DefaultValue",
            hex(static_cast<std::uint32_t>(*v), 8) + " is not a CiA 402 drive (low word 0x0192)");
  }
  const EdsSubObject* modes = d.find(0x6502, 0);
  if (const auto v = known_default(modes); v && (*v & (1u << 9)) == 0) {
    c.error(modes->lines.default_value, modes->section, "DefaultValue",
            modes->default_value->text + ": supported drive modes without cyclic synchronous torque (bit 9)");
  }
  // Each mapping's sub-index 0 takes the number of entries the set-up writes.
  const app::DriveSetup setup = setup_for(o);
  for (int k = 0; k < setup.step_count(); ++k) {
    const app::SetupStep& s = setup.step(k);
    const bool mapping = rpdo_mapping(s.address.index) || tpdo_mapping(s.address.index);
    if (s.upload || !mapping || s.address.subindex != 0 || s.value == 0) continue;
    const EdsSubObject* count = d.find(s.address.index, 0);
    if (count != nullptr && count->high_limit && count->high_limit->bits && !count->high_limit->node_relative &&
        *count->high_limit->bits < s.value) {
      c.error(count->lines.high_limit, count->section, "HighLimit",
              count->high_limit->text + ": the standard profile maps " + std::to_string(s.value) + " entries");
    }
  }

  // The bus: pvg runs it at 1 Mbit/s (the nominal rate on FD).
  const DeviceInfo& dev = d.device;
  const auto line_of = [&](const char* key) {
    const auto it = dev.lines.find(key);
    return it == dev.lines.end() ? dev.line : it->second;
  };
  if (dev.line != 0 && !dev.bit_rates_kbit.contains(1000)) {
    c.error(line_of("baudrate_1000"), "DeviceInfo", "BaudRate_1000", "not 1: the pvg bus runs at 1 Mbit/s");
  }
  if (dev.line != 0 && dev.granularity > 8) {
    c.error(line_of("granularity"), "DeviceInfo", "Granularity",
            std::to_string(dev.granularity) + ": the standard profile maps 8-, 16- and 32-bit objects, so it must be 1..8");
  }
  if (o.bus == Bus::fd && !dev.can_fd) {
    if (dev.can_fd_line != 0) {
      c.error(dev.can_fd_line, "PvgDeviceInfo", "CanFd", "0: the FD profile needs a CAN FD drive");
    } else {
      c.error(dev.line, "DeviceInfo", "", "not a CAN FD drive (no [PvgDeviceInfo] CanFd=1); the FD profile needs one");
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Diagnostic& a, const Diagnostic& b) {
    const auto order = [](int line) { return line == 0 ? std::numeric_limits<int>::max() : line; };
    return order(a.line) < order(b.line);
  });
  return out;
}

void require_standard_profile(const DriveDescription& drive, const ProfileOptions& options) {
  auto errors = check_standard_profile(drive, options);
  if (!errors.empty()) throw EdsError(std::move(errors));
}

}  // namespace pvg::eds
