// Host side of the ISO-TP interop steps (socketcan.vm.sh): checks a candump -L log of
// vcan0, recorded while pvg's endpoint and the kernel's can-isotp exchanged messages
// with a block size and STmin, as an independent witness of the timing both senders
// kept. For each direction (data on 0x6A0 with its flow control on 0x6A1, and the
// reverse) every consecutive frame after a CTS counts against that FC's block size, and
// the gap between two CFs of one block must be at least its STmin.
//
//   check_isotp_log LOG
//
// candump stamps a frame when the kernel hands it to its socket; the guest's clock has a
// timekeeping jitter of a few per cent between the clocks of sender and recorder
// (docs/socketcan-vm.md, "Tolerances"), so a gap counts as kept down to 90 % of STmin.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "pvg/can/ids.hpp"
#include "pvg/can/isotp_frame.hpp"
#include "pvg/canlog/parse.hpp"

namespace {

using pvg::canlog::Record;
namespace isotp = pvg::can::isotp;

struct Direction {
  std::uint32_t data_id;
  std::uint32_t fc_id;
  const char* name;
  // What the log showed.
  int messages = 0;      // first frames
  int blocks = 0;        // CTS flow controls
  int cfs = 0;
  long min_gap_us = -1;  // shortest CF gap inside a block
  std::uint32_t st_min_of_min_gap_us = 0;
  // The FC in force.
  std::uint8_t block_size = 0;
  std::uint32_t st_min_us = 0;
  int in_block = 0;
  const Record* last_cf = nullptr;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: check_isotp_log CANDUMP_LOG\n");
    return 2;
  }
  const std::string path = argv[1];
  std::vector<Record> log;
  std::string error;
  if (!pvg::canlog::read_log_file(path, log, error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  Direction dirs[] = {
      {pvg::can::id::kIsoTpHostToApp, pvg::can::id::kIsoTpAppToHost, "kernel -> pvg"},
      {pvg::can::id::kIsoTpAppToHost, pvg::can::id::kIsoTpHostToApp, "pvg -> kernel"},
  };
  int findings = 0;
  auto finding = [&](const Record& r, const std::string& what) {
    if (findings++ < 20) std::printf("%s:%zu: %s\n", path.c_str(), r.line, what.c_str());
  };
  for (const Record& r : log) {
    if (r.frame.length == 0) continue;
    const std::uint8_t pci = r.frame.data[0];
    for (Direction& d : dirs) {
      if (r.frame.id == d.fc_id && isotp::pci_type(pci) == isotp::PciType::flow_control) {
        if (isotp::low_nibble(pci) != static_cast<std::uint8_t>(isotp::FlowStatus::continue_to_send)) continue;
        if (r.frame.length < isotp::kFlowControlBytes) {
          finding(r, "flow control shorter than 3 bytes");
          continue;
        }
        d.block_size = r.frame.data[1];
        d.st_min_us = isotp::st_min_us(r.frame.data[2]);
        d.in_block = 0;
        d.last_cf = nullptr;
        ++d.blocks;
      } else if (r.frame.id == d.data_id && isotp::pci_type(pci) == isotp::PciType::first) {
        ++d.messages;
      } else if (r.frame.id == d.data_id && isotp::pci_type(pci) == isotp::PciType::consecutive) {
        ++d.cfs;
        if (d.blocks == 0) {
          finding(r, std::string(d.name) + ": consecutive frame before any flow control");
          continue;
        }
        if (d.block_size != 0 && ++d.in_block > d.block_size) {
          finding(r, std::string(d.name) + ": CF " + std::to_string(d.in_block) + " of a block of " +
                         std::to_string(d.block_size));
        }
        if (d.last_cf != nullptr) {
          const long gap = static_cast<long>(r.time_us - d.last_cf->time_us);
          if (d.min_gap_us < 0 || gap < d.min_gap_us) {
            d.min_gap_us = gap;
            d.st_min_of_min_gap_us = d.st_min_us;
          }
          if (static_cast<double>(gap) < 0.9 * d.st_min_us) {
            finding(r, std::string(d.name) + ": CF " + std::to_string(gap) + " us after the previous one, STmin " +
                           std::to_string(d.st_min_us) + " us");
          }
        }
        d.last_cf = &r;
      }
    }
  }
  if (dirs[0].messages + dirs[0].blocks + dirs[1].messages + dirs[1].blocks == 0) {
    // The steps that record it skip when the VM kernel has no can-isotp (and say so).
    std::printf("%s: no ISO-TP frame at all: skipped (see the isotp.* steps)\n", path.c_str());
    return 77;
  }
  for (const Direction& d : dirs) {
    std::printf("%s: %d messages, %d CTS, %d CFs, shortest CF gap in a block %ld us (STmin then %u us)\n", d.name,
                d.messages, d.blocks, d.cfs, d.min_gap_us, d.st_min_of_min_gap_us);
    if (d.messages == 0 || d.cfs == 0) {
      std::printf("%s: no segmented message in %s\n", d.name, path.c_str());
      ++findings;
    }
  }
  std::printf("%s: %zu frames, %d findings\n", path.c_str(), log.size(), findings);
  return findings == 0 ? 0 : 1;
}
