#include "pvg/host/signing.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/rand.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "pvg/host/read_file.hpp"

namespace pvg::host {
namespace {

constexpr std::size_t kMaxKeyFileBytes = 64 * 1024;

struct PkeyFree {
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
};
struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct CtxFree {
  void operator()(EVP_MD_CTX* c) const { EVP_MD_CTX_free(c); }
};
using Pkey = std::unique_ptr<EVP_PKEY, PkeyFree>;
using Bio = std::unique_ptr<BIO, BioFree>;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "unknown OpenSSL error";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

Bio memory_bio(const std::string& text) {
  return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 ? std::string(data, static_cast<std::size_t>(n)) : std::string();
}

std::string not_ed25519(const std::string& path, const char* what) {
  return path + ": not an Ed25519 " + std::string(what) + " (pvg keygen, or openssl genpkey -algorithm ed25519)";
}

std::string raw_public(const std::string& path, EVP_PKEY* key, keys::PublicKey& out) {
  std::size_t n = out.size();
  if (EVP_PKEY_get_raw_public_key(key, out.data(), &n) != 1 || n != out.size()) {
    return path + ": cannot read the public key: " + openssl_error();
  }
  return {};
}

}  // namespace

std::string read_signing_key(const std::string& path, SigningKey& out) {
  std::string text, error;
  if (!read_file(path, text, error, kMaxKeyFileBytes)) return error;
  const Bio bio = memory_bio(text);
  const Pkey key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  if (!key) {
    ERR_clear_error();
    return path + ": not a PEM private key (an encrypted key is not supported)";
  }
  if (EVP_PKEY_get_base_id(key.get()) != EVP_PKEY_ED25519) return not_ed25519(path, "private key");
  std::size_t n = out.seed.size();
  if (EVP_PKEY_get_raw_private_key(key.get(), out.seed.data(), &n) != 1 || n != out.seed.size()) {
    return path + ": cannot read the private key: " + openssl_error();
  }
  return raw_public(path, key.get(), out.public_key);
}

std::string read_public_key(const std::string& path, keys::PublicKey& out) {
  std::string text, error;
  if (!read_file(path, text, error, kMaxKeyFileBytes)) return error;
  Bio bio = memory_bio(text);
  Pkey key(PEM_read_bio_PUBKEY(bio.get(), nullptr, nullptr, nullptr));
  if (!key) {  // a private key holds its public half
    ERR_clear_error();
    bio = memory_bio(text);
    key.reset(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  }
  if (!key) {
    ERR_clear_error();
    return path + ": not a PEM public key (pvg keygen writes KEY.pub)";
  }
  if (EVP_PKEY_get_base_id(key.get()) != EVP_PKEY_ED25519) return not_ed25519(path, "key");
  return raw_public(path, key.get(), out);
}

std::string generate_signing_key(std::string& private_pem, std::string& public_pem) {
  std::unique_ptr<EVP_PKEY_CTX, decltype(&EVP_PKEY_CTX_free)> ctx(EVP_PKEY_CTX_new_id(EVP_PKEY_ED25519, nullptr),
                                                                   &EVP_PKEY_CTX_free);
  EVP_PKEY* raw = nullptr;
  if (!ctx || EVP_PKEY_keygen_init(ctx.get()) != 1 || EVP_PKEY_keygen(ctx.get(), &raw) != 1) {
    return "cannot generate an Ed25519 key: " + openssl_error();
  }
  const Pkey key(raw);
  const Bio priv(BIO_new(BIO_s_mem())), pub(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PrivateKey(priv.get(), key.get(), nullptr, nullptr, 0, nullptr, nullptr) != 1 ||
      PEM_write_bio_PUBKEY(pub.get(), key.get()) != 1) {
    return "cannot encode the key as PEM: " + openssl_error();
  }
  private_pem = bio_text(priv.get());
  public_pem = bio_text(pub.get());
  return {};
}

std::string sign_message(const SigningKey& key, std::span<const std::uint8_t> message,
                         std::array<std::uint8_t, 64>& signature) {
  const Pkey pkey(EVP_PKEY_new_raw_private_key(EVP_PKEY_ED25519, nullptr, key.seed.data(), key.seed.size()));
  const std::unique_ptr<EVP_MD_CTX, CtxFree> ctx(EVP_MD_CTX_new());
  std::size_t n = signature.size();
  if (!pkey || !ctx || EVP_DigestSignInit(ctx.get(), nullptr, nullptr, nullptr, pkey.get()) != 1 ||
      EVP_DigestSign(ctx.get(), signature.data(), &n, message.data(), message.size()) != 1 || n != signature.size()) {
    return "Ed25519 signing failed: " + openssl_error();
  }
  return {};
}

std::string key_id_hex(const keys::KeyId& id) {
  std::string s;
  char buf[3];
  for (const std::uint8_t b : id) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    s += buf;
  }
  return s;
}

std::string read_key_area_file(const std::string& path, keys::TrustedKeys& out) {
  std::string bytes, error;
  if (!read_file(path, bytes, error, keys::kKeyAreaBytes + 1)) return error;
  if (bytes.size() != keys::kKeyAreaBytes) {
    return path + ": " + std::to_string(bytes.size()) + " bytes; a key area file (pvg provision) holds exactly " +
           std::to_string(keys::kKeyAreaBytes);
  }
  out = keys::decode_key_area(std::span<const std::uint8_t, keys::kKeyAreaBytes>(
      reinterpret_cast<const std::uint8_t*>(bytes.data()), keys::kKeyAreaBytes));
  return {};
}

std::string generate_mac_key(keys::MacKey& out) {
  if (RAND_bytes(out.data(), static_cast<int>(out.size())) != 1) return "cannot make a MAC key: " + openssl_error();
  return "";
}

}  // namespace pvg::host
