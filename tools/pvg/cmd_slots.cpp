// `pvg slots IMAGE -o FILE [--board stm32g474]`: the bytes a board's A/B image slots hold
// after IMAGE was installed on an erased flash (image::ImageSlots: the image in slot A and
// its commit record), for writing with a programmer: tools/flash.sh --image writes the
// file at bank 2 (0x0804 0000) of the NUCLEO-G474RE. The image must pass the validator
// (as any install); the board's rules are the app's to apply at boot.
#include <cstdio>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/image/format.hpp"
#include "pvg/image/slots.hpp"
#include "pvg/stm32g4/g4_flash.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"

namespace pvg::cli {

void add_slots_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("slots", "The A/B slot flash with IMAGE installed in slot A, for a programmer");
  static std::string image_path, output, board = "stm32g474";
  cmd->add_option("image", image_path, "Flash image (pvg pack / pvg train output)")->required();
  cmd->add_option("-o,--output", output, "Slot flash to write (raw bytes of the whole slot area)")->required();
  cmd->add_option("--board", board, "Board whose slot geometry to use")->check(CLI::IsMember({"stm32g474"}))
      ->capture_default_str();
  cmd->callback([] {
    std::string bytes, error;
    if (!host::read_file(image_path, bytes, error, image::max_image_bytes<DefaultLimits>())) fail("slots", error);
    const hal::FlashGeometry geometry = stm32g4::kBank2Geometry;  // 128 pages of 2 KiB, 8-byte program unit
    target_host::SimulatedNorFlash flash(geometry);
    image::ImageSlots<> slots(flash, image::split_in_halves(geometry));
    image::ImageModel<> scratch;
    (void)slots.boot(scratch);  // erased: nothing runs, slot A is the target
    const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
    const image::UpdateResult r = slots.install({data, bytes.size()});
    if (!r.ok()) {
      std::string why = image::to_string(r.status);
      if (r.status == image::UpdateStatus::invalid_image) {
        why += ": " + std::string(image::to_string(r.image.reason)) + " at byte " + std::to_string(r.image.offset);
      }
      fail("slots", image_path + ": " + why + " (nothing written)", Exit::refused);
    }
    std::string region(geometry.size_bytes(), '\0');
    if (flash.read(0, {reinterpret_cast<std::uint8_t*>(region.data()), region.size()}) != hal::FlashStatus::ok) {
      fail("slots", "reading the simulated flash back failed");
    }
    if (std::string e = host::write_file_atomically(output, region); !e.empty()) fail("slots", e);
    std::printf("wrote %s: %u bytes for %s bank 2 (0x%08X), %s in slot A (%zu bytes)\n", output.c_str(),
                geometry.size_bytes(), board.c_str(), stm32g4::kBank2Address, image_path.c_str(), bytes.size());
  });
}

}  // namespace pvg::cli
