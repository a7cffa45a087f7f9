// Writes the fuzzer's seed corpus: valid images of several shapes (guide, Gaussian and
// joint counts up to the limits, every mode) and two near misses, generated at build
// time rather than committed as binaries. Usage: pvg_image_fuzz_seeds DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pvg/image/validate.hpp"
#include "support/synthetic_image.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  using L = pvg::DefaultLimits;
  struct Shape {
    int guides, gaussians, dof;
  };
  const Shape shapes[] = {{1, 1, 1}, {2, 3, 7}, {1, 5, 7}, {3, 2, 6}, {4, 4, 7}, {L::kMaxGuides, L::kMaxGaussians, L::kMaxDof}};
  int written = 0;
  for (const Shape& s : shapes) {
    for (std::uint8_t mode = 0; mode <= 2; ++mode) {
      pvg::test::SyntheticImage img = pvg::test::make_synthetic(
          {.guides = s.guides, .gaussians = s.gaussians, .dof = s.dof, .sequence = static_cast<std::uint32_t>(written + 1)});
      img.params.default_mode = mode;
      if (mode == 1) pvg::test::add_fixed_form(img);  // and some with the fixed-point form
      const std::vector<std::uint8_t> bytes = img.encode();
      if (!pvg::image::check_image<L>(bytes).ok()) {
        std::fprintf(stderr, "seed %d is not valid\n", written);
        return 1;
      }
      const std::filesystem::path file = dir / ("seed-" + std::to_string(written) + ".img");
      std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                  static_cast<std::streamsize>(bytes.size()));
      ++written;
    }
  }
  // Two near misses, so the framing checks have starting points too: a cut header and
  // an image with one flipped bit (its hash no longer matches).
  const std::vector<std::uint8_t> base = pvg::test::make_synthetic().encode();
  const std::vector<std::uint8_t> cut(base.begin(), base.begin() + 40);
  std::vector<std::uint8_t> flipped = base;
  flipped[flipped.size() / 2] ^= 0x08;
  for (const std::vector<std::uint8_t>* bytes : {&cut, static_cast<const std::vector<std::uint8_t>*>(&flipped)}) {
    const std::filesystem::path file = dir / ("seed-" + std::to_string(written++) + ".img");
    std::ofstream(file, std::ios::binary).write(reinterpret_cast<const char*>(bytes->data()),
                                                static_cast<std::streamsize>(bytes->size()));
  }
  std::printf("wrote %d seed images to %s\n", written, dir.c_str());
  return 0;
}
