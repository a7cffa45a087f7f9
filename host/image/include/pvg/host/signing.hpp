// Ed25519 keys and signatures on the host, through OpenSSL (EVP_PKEY_ED25519): `pvg keygen`
// writes a key pair, `pvg pack/train --sign` signs images, `pvg provision` puts public
// keys into a board's key area and `pvg inspect --keys` judges images against one.
//
// Files (docs/image-format.md, "Signed images"):
//   private key  PEM "PRIVATE KEY" (PKCS #8, unencrypted, as `openssl genpkey -algorithm
//                ed25519` writes it), mode 0600;
//   public key   PEM "PUBLIC KEY" (SubjectPublicKeyInfo, as `openssl pkey -pubout`);
//   key area     the board's key area, exactly its 256 bytes (keys/key_area.hpp): what
//                `pvg provision` writes once and the board holds in its own flash area.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "pvg/keys/key_area.hpp"

namespace pvg::host {

struct SigningKey {
  keys::PublicKey public_key{};
  std::array<std::uint8_t, 32> seed{};  // the RFC 8032 private key
};

// Each returns "" on success, else what failed, naming the file.
std::string read_signing_key(const std::string& path, SigningKey& out);
// A public key PEM, or a private key PEM (its public half).
std::string read_public_key(const std::string& path, keys::PublicKey& out);
// A fresh key pair (OpenSSL's random generator), as the two PEM texts.
std::string generate_signing_key(std::string& private_pem, std::string& public_pem);
std::string sign_message(const SigningKey& key, std::span<const std::uint8_t> message,
                         std::array<std::uint8_t, 64>& signature);

// "1a2b3c4d5e6f7081": the key id (keys::key_id) in hex.
std::string key_id_hex(const keys::KeyId& id);

// A host-command MAC key (pvg/app/command_auth.hpp): 32 bytes from OpenSSL's random
// generator. The file holds exactly them (read by cli_support.hpp's read_mac_key).
std::string generate_mac_key(keys::MacKey& out);

// A key area file: exactly kKeyAreaBytes; its state may be blank, provisioned or corrupt.
std::string read_key_area_file(const std::string& path, keys::TrustedKeys& out);

}  // namespace pvg::host
