#include "pvg/host/dbc.hpp"

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "pvg/can/secured_message_table.hpp"

namespace pvg::host {
namespace {

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.15g", v);
  return buf;
}

std::string message_name(const can::MessageSpec& m, int node) {
  return node > 0 ? std::string(m.name) + "_" + std::to_string(node) : std::string(m.name);
}

std::string sender_name(const can::MessageSpec& m, int node) {
  if (std::string(m.sender) == "DRIVE") return "DRIVE_" + std::to_string(node);
  return m.sender;
}

std::string receivers(const can::MessageSpec& m, int node, int drives) {
  const std::string s = m.sender;
  if (s == "DRIVE" || s == "HOST") return "APP";
  if (node > 0) return "DRIVE_" + std::to_string(node);
  std::string r;
  for (int n = 1; n <= drives; ++n) r += (n > 1 ? "," : "") + std::string("DRIVE_") + std::to_string(n);
  if (std::string(m.name).rfind("HOST_", 0) == 0) r = "HOST";
  return r;
}

void signal_line(std::ostringstream& o, const can::SignalSpec& s, const std::string& name, int start_byte,
                 const std::string& rx) {
  const double lo = s.is_signed ? -static_cast<double>(1ull << (s.bits - 1)) : 0.0;
  const double hi = s.is_signed ? static_cast<double>((1ull << (s.bits - 1)) - 1) : static_cast<double>((1ull << s.bits) - 1);
  o << " SG_ " << name << " : " << start_byte * 8 << "|" << int(s.bits) << "@1" << (s.is_signed ? "-" : "+") << " ("
    << number(s.factor) << ",0) [" << number(lo * s.factor) << "|" << number(hi * s.factor) << "] \"" << s.unit
    << "\" " << rx << "\n";
}

struct ValueTable {
  const char* message;
  const char* signal;
  std::string values;
};

// The app's states as the status frame numbers them (pvg/app_state.hpp).
std::string app_state_values() {
  std::string v;
  for (int s = 0; s <= static_cast<int>(app::AppState::fault); ++s) {
    std::string name = app::to_string(static_cast<app::AppState>(s));
    for (char& c : name) c = c == ' ' ? '_' : c;
    v += (s > 0 ? " " : "") + std::to_string(s) + " \"" + name + "\"";
  }
  return v;
}

const ValueTable kValues[] = {
    {"NMT", "Command", "1 \"start\" 2 \"stop\" 128 \"pre_operational\" 129 \"reset_node\" 130 \"reset_communication\""},
    {"HEARTBEAT", "State", "0 \"boot_up\" 4 \"stopped\" 5 \"operational\" 127 \"pre_operational\""},
    {"HOST_COMMAND", "Command", "1 \"set_mode\" 2 \"enable\" 3 \"disable\" 4 \"read_counter\""},
    {"HOST_ACK", "Result", "0 \"accepted\" 1 \"unknown_command\" 2 \"bad_argument\" 3 \"not_now\""},
    {"HOST_STATUS", "State", app_state_values()},
    {"HOST_STATUS", "Mode", "0 \"zero\" 1 \"soft\" 2 \"hard\""},
    {"HOST_EVENT", "Event", "1 \"task_complete\""},
    {"HOST_FRESHNESS", "Link", "0 \"host_command\" 1 \"update\""},
};

}  // namespace

std::string make_dbc(can::BusProfile profile, int drives, can::CyclicProfile cyclic, bool authenticated) {
  std::ostringstream o;
  o << "VERSION \"pvg CAN protocol, ";
  if (cyclic == can::CyclicProfile::standard) o << "standard CiA 402 PDOs, ";
  o << can::to_string(profile) << " profile, " << drives << " drives\"\n\n";
  o << "NS_ :\n\tCM_\n\tBA_DEF_\n\tBA_\n\tVAL_\n\tBA_DEF_DEF_\n\nBS_:\n\nBU_: APP HOST";
  for (int n = 1; n <= drives; ++n) o << " DRIVE_" << n;
  o << "\n\n";
  std::ostringstream comments, attributes, values;
  std::vector<const can::MessageSpec*> rows;
  for (const can::MessageSpec& row : can::kMessages) {
    const can::MessageSpec& m = can::in_profile(row, cyclic);
    rows.push_back(authenticated ? &can::in_authenticated(m) : &m);
  }
  if (authenticated) rows.push_back(&can::kSecuredMessages[1]);  // HOST_FRESHNESS
  for (const can::MessageSpec* mp : rows) {
    const can::MessageSpec& m = *mp;
    const std::uint8_t len = can::message_length(m, profile, drives, cyclic);
    if (len == 0) continue;
    for (int node = m.per_node ? 1 : 0; node <= (m.per_node ? drives : 0); ++node) {
      const std::uint32_t id = m.id + static_cast<std::uint32_t>(node);
      const std::string name = message_name(m, node);
      const std::string rx = receivers(m, node, drives);
      o << "BO_ " << id << " " << name << ": " << int(len) << " " << sender_name(m, node) << "\n";
      for (int i = 0; i < m.signal_count; ++i) {
        const can::SignalSpec& s = m.signals[i];
        if (s.start_byte + s.bits / 8 > len) continue;  // not on this profile (classic feedback: no velocity)
        if (s.slot_stride == 0) {
          signal_line(o, s, s.name, s.start_byte, rx);
        } else {
          for (int slot = 0; slot < drives; ++slot) {
            signal_line(o, s, std::string(s.name) + "_" + std::to_string(slot + 1), s.start_byte + s.slot_stride * slot,
                        "DRIVE_" + std::to_string(slot + 1));
          }
        }
      }
      o << "\n";
      comments << "CM_ BO_ " << id << " \"" << m.comment << "\";\n";
      if (can::message_is_fd(m, profile)) attributes << "BA_ \"VFrameFormat\" BO_ " << id << " 14;\n";
      for (const ValueTable& v : kValues) {
        if (std::string(v.message) == m.name) values << "VAL_ " << id << " " << v.signal << " " << v.values << " ;\n";
      }
    }
  }
  o << comments.str() << "\n";
  o << "BA_DEF_ BO_ \"VFrameFormat\" ENUM \"StandardCAN\",\"ExtendedCAN\",\"reserved\",\"J1939PG\",\"reserved\","
       "\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\",\"reserved\","
       "\"reserved\",\"StandardCAN_FD\",\"ExtendedCAN_FD\";\n";
  o << "BA_DEF_ \"BusType\" STRING ;\n";
  o << "BA_DEF_DEF_ \"VFrameFormat\" \"StandardCAN\";\n";
  o << "BA_DEF_DEF_ \"BusType\" \"CAN\";\n";
  o << "BA_ \"BusType\" \"" << (profile == can::BusProfile::fd ? "CAN FD" : "CAN") << "\";\n";
  o << attributes.str() << "\n" << values.str();
  return o.str();
}

namespace {

std::string hex_id(std::uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%03X", static_cast<unsigned>(id));
  return buf;
}

std::string bytes_on(const can::MessageSpec& m, can::BusProfile p, int drives, can::CyclicProfile c) {
  const std::uint8_t len = can::message_length(m, p, drives, c);
  if (len == 0) return "—";
  return std::to_string(len) + (can::message_is_fd(m, p) ? " FD" : "");
}

std::string byte_range(int first, int bits) {
  const int last = first + bits / 8 - 1;
  return last == first ? std::to_string(first) : std::to_string(first) + "–" + std::to_string(last);
}

std::string layout(const can::MessageSpec& m) {
  std::string out;
  bool slots_named = false;
  for (int i = 0; i < m.signal_count; ++i) {
    const can::SignalSpec& s = m.signals[i];
    if (!out.empty()) out += " · ";
    if (s.slot_stride != 0 && !slots_named) {
      out += "drive n at " + std::to_string(s.start_byte) + "+" + std::to_string(s.slot_stride) + "(n−1): ";
      slots_named = true;
    }
    out += (s.slot_stride != 0 ? "+" + byte_range(s.start_byte - m.bytes, s.bits) : byte_range(s.start_byte, s.bits)) +
           " " + s.name;
    const bool scaled = s.factor != 1.0;
    if (scaled || s.unit[0] != '\0') {
      out += " [";
      if (scaled) out += number(s.factor) + (s.unit[0] != '\0' ? " " : "");
      out += std::string(s.unit) + "]";
    }
    if (s.is_signed) out += " (signed)";
  }
  return out;
}

}  // namespace

namespace {

void table_head(std::ostringstream& o) {
  o << "| id | frame | sender | bytes, fd profile | bytes, classic profile | payload: byte(s) field [scale unit] |\n";
  o << "|---|---|---|---|---|---|\n";
}

void frame_row(std::ostringstream& o, const can::MessageSpec& m, int drives, can::CyclicProfile cyclic) {
  const std::string sender = std::string(m.sender) == "DRIVE" ? "drive n" : (std::string(m.sender) == "APP" ? "app" : "host");
  o << "| " << hex_id(m.id) << (m.per_node ? "+n" : "") << " | " << m.name << " | " << sender << " | "
    << bytes_on(m, can::BusProfile::fd, drives, cyclic) << " | " << bytes_on(m, can::BusProfile::classic, drives, cyclic)
    << " | " << layout(m) << " |\n";
}

}  // namespace

std::string make_frame_table(int drives, can::CyclicProfile cyclic) {
  std::ostringstream o;
  table_head(o);
  for (const can::MessageSpec& row : can::kMessages) frame_row(o, can::in_profile(row, cyclic), drives, cyclic);
  return o.str();
}

std::string make_secured_frame_table() {
  std::ostringstream o;
  table_head(o);
  for (const can::MessageSpec& m : can::kSecuredMessages) frame_row(o, m, 1, can::CyclicProfile::pvg_e2e);
  return o.str();
}

const can::MessageSpec* find_message(std::uint32_t id, can::BusProfile profile, int drives, int& node,
                                     can::CyclicProfile cyclic) {
  for (const can::MessageSpec& row : can::kMessages) {
    const can::MessageSpec& m = can::in_profile(row, cyclic);
    if (can::message_length(m, profile, drives, cyclic) == 0) continue;
    if (m.per_node) {
      if (id > m.id && id <= m.id + static_cast<std::uint32_t>(drives)) {
        node = static_cast<int>(id - m.id);
        return &m;
      }
    } else if (id == m.id) {
      node = 0;
      return &m;
    }
  }
  return nullptr;
}

std::int64_t raw_signal(const hal::CanFrame& f, const can::SignalSpec& s, int slot) {
  const std::size_t start = s.start_byte + static_cast<std::size_t>(s.slot_stride) * static_cast<std::size_t>(slot);
  std::uint64_t v = 0;
  for (int b = 0; b < s.bits / 8; ++b) v |= std::uint64_t{f.data[start + static_cast<std::size_t>(b)]} << (8 * b);
  if (s.is_signed && s.bits < 64 && (v >> (s.bits - 1)) & 1u) v |= ~0ull << s.bits;
  return static_cast<std::int64_t>(v);
}

}  // namespace pvg::host
