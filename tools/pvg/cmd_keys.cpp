// `pvg keygen` and `pvg provision`: the keys of signed images (docs/image-format.md,
// "Signed images").
//
//   pvg keygen -o KEY                      KEY: Ed25519 private key, PEM, mode 0600;
//                                          KEY.pub: its public key, PEM (SubjectPublicKeyInfo)
//   pvg keygen --mac -o FILE               FILE: a host-command MAC key, 32 random bytes, mode 0600
//   pvg provision -o BOARD --key KEY.pub   the board's key area (256 bytes), written once:
//                 [--key ...] [--mac-key F]  up to 4 keys; F: the 32-byte host-command MAC key
//
// keygen never replaces a key file (a lost signing key cannot be recovered). provision
// applies the board's own rule (keys/key_area.hpp provision_key_area) to the file: an
// absent or erased file gets the key area; one holding the same key area (same keys, same
// order, same MAC key) stays as it is; one holding another, or a damaged one, is refused
// (exit 2) and left untouched.
#include <sys/stat.h>

#include <cstdio>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "commands.hpp"
#include "pvg/host/atomic_write.hpp"
#include "pvg/host/read_file.hpp"
#include "pvg/host/signing.hpp"
#include "pvg/keys/key_area.hpp"
#include "pvg/target_host/simulated_nor_flash.hpp"

namespace pvg::cli {
namespace {

bool exists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

void keygen(const std::string& out) {
  const std::string pub = out + ".pub";
  check_outputs("keygen", {}, {{"-o", out}, {"-o (public key)", pub}});
  for (const std::string& p : {out, pub}) {
    if (exists(p)) fail("keygen", p + ": exists; pvg keygen never replaces a key (remove it first)");
  }
  std::string private_pem, public_pem;
  if (std::string e = host::generate_signing_key(private_pem, public_pem); !e.empty()) fail("keygen", e);
  const host::OutputFile files[] = {{out, private_pem, 0600}, {pub, public_pem, 0644}};
  if (std::string e = host::write_files_atomically(files); !e.empty()) fail("keygen", e);
  keys::PublicKey key{};
  if (std::string e = host::read_public_key(pub, key); !e.empty()) fail("keygen", e);
  std::printf("wrote %s (private key, mode 0600) and %s (public key): key id %s\n", out.c_str(), pub.c_str(),
              host::key_id_hex(keys::key_id(key)).c_str());
}

void mac_keygen(const std::string& out) {
  check_outputs("keygen", {}, {{"-o", out}});
  if (exists(out)) fail("keygen", out + ": exists; pvg keygen never replaces a key (remove it first)");
  keys::MacKey key{};
  if (std::string e = host::generate_mac_key(key); !e.empty()) fail("keygen", e);
  const host::OutputFile files[] = {{out, std::string(key.begin(), key.end()), 0600}};
  if (std::string e = host::write_files_atomically(files); !e.empty()) fail("keygen", e);
  std::printf("wrote %s (host-command MAC key, 32 bytes, mode 0600): give it to pvg provision --mac-key and to the "
              "tools that command the board (--mac-key)\n",
              out.c_str());
}

struct ProvisionArgs {
  std::string output;
  std::vector<std::string> keys;
  std::string mac_key;
};

void provision(const ProvisionArgs& a) {
  std::vector<host::NamedFile> inputs;
  for (const std::string& k : a.keys) inputs.push_back({"--key", k});
  if (!a.mac_key.empty()) inputs.push_back({"--mac-key", a.mac_key});
  check_outputs("provision", inputs, {{"-o", a.output}});
  if (a.keys.size() > keys::kMaxTrustedKeys) {
    fail("provision", std::to_string(a.keys.size()) + " --key options; a key area holds at most " +
                          std::to_string(keys::kMaxTrustedKeys));
  }
  keys::TrustedKeys content;
  content.key_count = static_cast<std::uint8_t>(a.keys.size());
  for (std::size_t i = 0; i < a.keys.size(); ++i) {
    if (std::string e = host::read_public_key(a.keys[i], content.keys[i]); !e.empty()) fail("provision", "--key " + e);
    for (std::size_t k = 0; k < i; ++k) {
      if (content.keys[k] == content.keys[i]) fail("provision", "--key " + a.keys[i] + ": the same key as " + a.keys[k]);
    }
  }
  if (!a.mac_key.empty()) {
    if (std::string e = read_mac_key(a.mac_key, content.mac_key); !e.empty()) fail("provision", "--mac-key " + e);
    content.has_mac_key = true;
  }
  if (content.key_count == 0 && !content.has_mac_key) fail("provision", "nothing to provision: give --key or --mac-key");

  // The board's key area as a flash of its own, holding what the file holds.
  const hal::FlashGeometry geometry{.sector_size_bytes = keys::kKeyAreaBytes, .sector_count = 1, .program_unit_bytes = 8};
  target_host::SimulatedNorFlash flash(geometry);
  std::string before;
  if (exists(a.output)) {
    std::string error;
    if (!host::read_file(a.output, before, error, keys::kKeyAreaBytes + 1)) fail("provision", error);
    if (before.size() != keys::kKeyAreaBytes) {
      fail("provision", a.output + ": " + std::to_string(before.size()) + " bytes, not a key area file (" +
                            std::to_string(keys::kKeyAreaBytes) + " bytes); left untouched", Exit::refused);
    }
    const auto* b = reinterpret_cast<const std::uint8_t*>(before.data());
    if (std::any_of(before.begin(), before.end(), [](char c) { return static_cast<std::uint8_t>(c) != 0xFF; }) &&
        flash.program(0, {b, before.size()}) != hal::FlashStatus::ok) {
      fail("provision", a.output + ": cannot load the key area");
    }
  }
  const keys::KeyAreaStatus s = keys::provision_key_area(flash, 0, content);
  if (s == keys::KeyAreaStatus::already_provisioned || s == keys::KeyAreaStatus::corrupt) {
    fail("provision", a.output + ": refused: " + keys::to_string(s) + "; left untouched", Exit::refused);
  }
  if (s != keys::KeyAreaStatus::ok) fail("provision", a.output + ": " + keys::to_string(s));
  const std::string_view after(reinterpret_cast<const char*>(flash.contents().data()), flash.contents().size());
  if (after == before) {
    std::printf("%s: already provisioned with these keys; unchanged\n", a.output.c_str());
    return;
  }
  if (std::string e = host::write_file_atomically(a.output, after); !e.empty()) fail("provision", e);
  std::printf("wrote %s: key area with %u key(s)%s\n", a.output.c_str(), static_cast<unsigned>(content.key_count),
              content.has_mac_key ? " and the host-command MAC key" : "");
  for (std::size_t i = 0; i < content.key_count; ++i) {
    std::printf("  key %zu: id %s (%s)\n", i + 1, host::key_id_hex(keys::key_id(content.keys[i])).c_str(),
                a.keys[i].c_str());
  }
}

}  // namespace

void add_keys_commands(CLI::App& app) {
  auto* gen = app.add_subcommand("keygen", "Make an Ed25519 image-signing key: KEY (private, mode 0600) and KEY.pub");
  static std::string key_path;
  static bool mac = false;
  gen->add_option("-o,--output", key_path, "Private key file to write; the public key goes to it + .pub")->required();
  gen->add_flag("--mac", mac, "Write a host-command MAC key instead (32 random bytes, mode 0600)");
  gen->callback([] { mac ? mac_keygen(key_path) : keygen(key_path); });

  auto* prov = app.add_subcommand(
      "provision", "Write a board's key area once: the public keys it trusts to sign images, the host-command MAC key");
  static ProvisionArgs a;
  prov->add_option("-o,--output", a.output, "The board's key area file (256 bytes; written once)")->required();
  prov->add_option("--key", a.keys, "A trusted public key (pvg keygen's KEY.pub), up to 4; repeatable");
  prov->add_option("--mac-key", a.mac_key, "The host-command MAC key: a file of exactly 32 bytes (pvg keygen --mac)");
  prov->callback([] { provision(a); });
}

}  // namespace pvg::cli
