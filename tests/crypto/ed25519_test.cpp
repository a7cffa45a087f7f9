// Ed25519 verification against RFC 8032 §7.1's vectors (which OpenSSL must reproduce
// from their secret keys, so the data here is the RFC's), every case of Wycheproof's
// ed25519_test.json with its expected verdict, and one input per refusal reason.
#include <openssl/evp.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pvg/crypto/ed25519.hpp"
#include "pvg/crypto/sha512.hpp"
#include "test_bytes.hpp"

namespace pvg::crypto {
namespace {

using test::Bytes;
using test::bytes_of;
using test::from_hex;
using test::to_hex;

struct Rfc8032Vector {
  const char* name;
  const char* secret;
  const char* public_key;
  Bytes message;
  const char* signature;
};

const char* const kTest1024Message =
    "08b8b2b733424243760fe426a4b54908632110a66c2f6591eabd3345e3e4eb98fa6e264bf09efe12ee50f8f54e9f77b1e355f6c50544e23fb1"
    "433ddf73be84d879de7c0046dc4996d9e773f4bc9efe5738829adb26c81b37c93a1b270b20329d658675fc6ea534e0810a4432826bf58c941e"
    "fb65d57a338bbd2e26640f89ffbc1a858efcb8550ee3a5e1998bd177e93a7363c344fe6b199ee5d02e82d522c4feba15452f80288a821a5791"
    "16ec6dad2b3b310da903401aa62100ab5d1a36553e06203b33890cc9b832f79ef80560ccb9a39ce767967ed628c6ad573cb116dbefefd75499"
    "da96bd68a8a97b928a8bbc103b6621fcde2beca1231d206be6cd9ec7aff6f6c94fcd7204ed3455c68c83f4a41da4af2b74ef5c53f1d8ac70bd"
    "cb7ed185ce81bd84359d44254d95629e9855a94a7c1958d1f8ada5d0532ed8a5aa3fb2d17ba70eb6248e594e1a2297acbbb39d502f1a8c6eb6"
    "f1ce22b3de1a1f40cc24554119a831a9aad6079cad88425de6bde1a9187ebb6092cf67bf2b13fd65f27088d78b7e883c8759d2c4f5c65adb75"
    "53878ad575f9fad878e80a0c9ba63bcbcc2732e69485bbc9c90bfbd62481d9089beccf80cfe2df16a2cf65bd92dd597b0707e0917af48bbb75"
    "fed413d238f5555a7a569d80c3414a8d0859dc65a46128bab27af87a71314f318c782b23ebfe808b82b0ce26401d2e22f04d83d1255dc51add"
    "d3b75a2b1ae0784504df543af8969be3ea7082ff7fc9888c144da2af58429ec96031dbcad3dad9af0dcbaaaf268cb8fcffead94f3c7ca495e0"
    "56a9b47acdb751fb73e666c6c655ade8297297d07ad1ba5e43f1bca32301651339e22904cc8c42f58c30c04aafdb038dda0847dd988dcda6f3"
    "bfd15c4b4c4525004aa06eeff8ca61783aacec57fb3d1f92b0fe2fd1a85f6724517b65e614ad6808d6f6ee34dff7310fdc82aebfd904b01e1d"
    "c54b2927094b2db68d6f903b68401adebf5a7e08d78ff4ef5d63653a65040cf9bfd4aca7984a74d37145986780fc0b16ac451649de6188a7db"
    "df191f64b5fc5e2ab47b57f7f7276cd419c17a3ca8e1b939ae49e488acba6b965610b5480109c8b17b80e1b7b750dfc7598d5d5011fd2dcc56"
    "00a32ef5b52a1ecc820e308aa342721aac0943bf6686b64b2579376504ccc493d97e6aed3fb0f9cd71a43dd497f01f17c0e2cb3797aa2a2f25"
    "6656168e6c496afc5fb93246f6b1116398a346f1a641f3b041e989f7914f90cc2c7fff357876e506b50d334ba77c225bc307ba537152f3f161"
    "0e4eafe595f6d9d90d11faa933a15ef1369546868a7f3a45a96768d40fd9d03412c091c6315cf4fde7cb68606937380db2eaaa707b4c4185c3"
    "2eddcdd306705e4dc1ffc872eeee475a64dfac86aba41c0618983f8741c5ef68d3a101e8a3b8cac60c905c15fc910840b94c00a0b9d0";

std::vector<Rfc8032Vector> rfc8032_vectors() {
  const Sha512Digest abc = sha512(bytes_of("abc"));
  return {
      {"TEST 1", "9d61b19deffd5a60ba844af492ec2cc44449c5697b326919703bac031cae7f60",
       "d75a980182b10ab7d54bfed3c964073a0ee172f3daa62325af021a68f707511a", {},
       "e5564300c360ac729086e2cc806e828a84877f1eb8e5d974d873e065224901555fb8821590a33bacc61e39701cf9b46bd25bf5f0595bbe24"
       "655141438e7a100b"},
      {"TEST 2", "4ccd089b28ff96da9db6c346ec114e0f5b8a319f35aba624da8cf6ed4fb8a6fb",
       "3d4017c3e843895a92b70aa74d1b7ebc9c982ccf2ec4968cc0cd55f12af4660c", from_hex("72"),
       "92a009a9f0d4cab8720e820b5f642540a2b27b5416503f8fb3762223ebdb69da085ac1e43e15996e458f3613d0f11d8c387b2eaeb4302a"
       "eeb00d291612bb0c00"},
      {"TEST 3", "c5aa8df43f9f837bedb7442f31dcb7b166d38535076f094b85ce3a2e0b4458f7",
       "fc51cd8e6218a1a38da47ed00230f0580816ed13ba3303ac5deb911548908025", from_hex("af82"),
       "6291d657deec24024827e69c3abe01a30ce548a284743a445e3680d7db5ac3ac18ff9b538d16f290ae67f760984dc6594a7c15e9716ed2"
       "8dc027beceea1ec40a"},
      {"TEST 1024", "f5e5767cf153319517630f226876b86c8160cc583bc013744c6bf255f5cc0ee5",
       "278117fc144c72340f67d0f2316e8386ceffbf2b2428c9c51fef7c597f1d426e", from_hex(kTest1024Message),
       "0aab4c900501b3e24d7cdf4663326a3a87df5e4843b2cbdb67cbf6e460fec350aa5371b1508f9f4528ecea23c436d94b5e8fcd4f681e30"
       "a6ac00a9704a188a03"},
      {"TEST SHA(abc)", "833fe62409237b9d62ec77587520911e9a759cec1d19755b7da901b96dca3d42",
       "ec172b93ad5e563bf4932c70e1245034c35467ef2efd4d64ebf819683467e2bf", Bytes(abc.begin(), abc.end()),
       "dc2a4459e7369633a52b1bf277839a00201009a3efbf3ecb69bea2186c26b58909351fc9ac90b3ecfdfbc7c66431e0303dca179c138ac1"
       "7ad9bef1177331a704"},
  };
}

struct PkeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};

// OpenSSL's public key and signature for a raw 32-byte secret key.
std::pair<Bytes, Bytes> openssl_sign(const Bytes& secret, const Bytes& message) {
  std::unique_ptr<EVP_PKEY, PkeyFree> key(
      EVP_PKEY_new_raw_private_key(EVP_PKEY_ED25519, nullptr, secret.data(), secret.size()));
  EXPECT_NE(key, nullptr);
  Bytes pub(32);
  std::size_t pub_len = pub.size();
  EXPECT_EQ(EVP_PKEY_get_raw_public_key(key.get(), pub.data(), &pub_len), 1);
  EVP_MD_CTX* ctx = EVP_MD_CTX_new();
  EXPECT_EQ(EVP_DigestSignInit(ctx, nullptr, nullptr, nullptr, key.get()), 1);
  Bytes sig(64);
  std::size_t sig_len = sig.size();
  EXPECT_EQ(EVP_DigestSign(ctx, sig.data(), &sig_len, message.data(), message.size()), 1);
  EVP_MD_CTX_free(ctx);
  return {pub, sig};
}

// begin(), the message in 61-byte parts, step() until a verdict; the steps are counted.
Ed25519Status stepped_verify(const Bytes& pub, const Bytes& msg, const Bytes& sig, int* steps = nullptr) {
  Ed25519Verifier verifier;
  Ed25519Status s = verifier.begin(pub, sig);
  if (s != Ed25519Status::ok) return s;
  for (std::size_t at = 0; at < msg.size(); at += 61) {
    verifier.update(std::span<const std::uint8_t>(msg).subspan(at, std::min<std::size_t>(61, msg.size() - at)));
  }
  int n = 0;
  do {
    s = verifier.step();
    ++n;
  } while (s == Ed25519Status::pending && n < 10'000);
  if (steps != nullptr) *steps = n;
  return s;
}

TEST(Ed25519, SteppedVerificationTakesBoundedStepsAndGivesTheOneShotVerdict) {
  for (const auto& v : rfc8032_vectors()) {
    const Bytes pub = from_hex(v.public_key), sig = from_hex(v.signature);
    int steps = 0;
    EXPECT_EQ(stepped_verify(pub, v.message, sig, &steps), Ed25519Status::ok) << v.name;
    // 4 for the key's root (251 squarings by 64) + reduce + recode + A's table + ≤ 32
    // of 8 positions (≤ 253) + 4 for the inversion (254 squarings by 64): at most 43.
    EXPECT_GE(steps, 30) << v.name << ": the work is spread";
    EXPECT_LE(steps, 43) << v.name;
    Bytes flipped = sig;
    flipped[5] ^= 1;
    EXPECT_EQ(stepped_verify(pub, v.message, flipped), Ed25519Status::bad_signature) << v.name;
  }
  Ed25519Verifier idle;
  EXPECT_EQ(idle.step(), Ed25519Status::not_started);
}

TEST(Ed25519, Rfc8032Section71) {
  for (const auto& v : rfc8032_vectors()) {
    const Bytes pub = from_hex(v.public_key), sig = from_hex(v.signature);
    const auto [openssl_pub, openssl_sig] = openssl_sign(from_hex(v.secret), v.message);
    EXPECT_EQ(to_hex(openssl_pub), v.public_key) << v.name << ": the vector is not the RFC's";
    EXPECT_EQ(to_hex(openssl_sig), v.signature) << v.name << ": the vector is not the RFC's";
    EXPECT_EQ(ed25519_verify(pub, v.message, sig), Ed25519Status::ok) << v.name;
    Bytes wrong = v.message;
    wrong.push_back(0);
    EXPECT_EQ(ed25519_verify(pub, wrong, sig), Ed25519Status::bad_signature) << v.name;
  }
}

TEST(Ed25519, EveryWycheproofCaseGetsItsVerdict) {
  const auto doc = nlohmann::json::parse(test::read_vector_file("ed25519_test.json"));
  int cases = 0;
  std::map<std::string, int> refused_by;  // reason → cases, printed for the docs
  for (const auto& group : doc.at("testGroups")) {
    const Bytes pub = from_hex(group.at("publicKey").at("pk").get<std::string>());
    for (const auto& t : group.at("tests")) {
      const int id = t.at("tcId").get<int>();
      const Bytes msg = from_hex(t.at("msg").get<std::string>());
      const Bytes sig = from_hex(t.at("sig").get<std::string>());
      const std::string result = t.at("result").get<std::string>();
      ASSERT_TRUE(result == "valid" || result == "invalid") << "tcId " << id << ": unexpected result " << result;
      const Ed25519Status status = ed25519_verify(pub, msg, sig);
      EXPECT_EQ(status == Ed25519Status::ok, result == "valid")
          << "tcId " << id << " (" << t.at("comment").get<std::string>() << "): " << to_string(status);
      // In bounded steps (begin, update, step until done): the same verdict, same reason.
      EXPECT_EQ(stepped_verify(pub, msg, sig), status) << "tcId " << id << ": stepped";
      if (status != Ed25519Status::ok) ++refused_by[to_string(status)];
      ++cases;
    }
  }
  EXPECT_EQ(cases, doc.at("numberOfTests").get<int>());
  for (const auto& [reason, n] : refused_by) std::printf("wycheproof: %d refused: %s\n", n, reason.c_str());
}

class Ed25519Reasons : public ::testing::Test {
 protected:
  Rfc8032Vector v = rfc8032_vectors()[1];
  Bytes pub = from_hex(v.public_key);
  Bytes sig = from_hex(v.signature);
};

TEST_F(Ed25519Reasons, Lengths) {
  Bytes short_key(pub.begin(), pub.end() - 1);
  EXPECT_EQ(ed25519_verify(short_key, v.message, sig), Ed25519Status::wrong_key_length);
  Bytes long_sig = sig;
  long_sig.push_back(0);
  EXPECT_EQ(ed25519_verify(pub, v.message, long_sig), Ed25519Status::wrong_signature_length);
  EXPECT_EQ(ed25519_verify(pub, v.message, {}), Ed25519Status::wrong_signature_length);
}

TEST_F(Ed25519Reasons, SAtOrAboveTheOrderIsMalleable) {
  // S + L verifies the same equation; RFC 8032 §5.1.7 requires refusing it.
  const Bytes order = from_hex("edd3f55c1a631258d69cf7a2def9de1400000000000000000000000000000010");
  Bytes malleated = sig;
  unsigned carry = 0;
  for (std::size_t i = 0; i < 32; ++i) {
    carry += unsigned{malleated[32 + i]} + order[i];
    malleated[32 + i] = static_cast<std::uint8_t>(carry);
    carry >>= 8;
  }
  EXPECT_EQ(ed25519_verify(pub, v.message, malleated), Ed25519Status::non_canonical_s);
  Bytes s_is_l = sig;
  std::copy(order.begin(), order.end(), s_is_l.begin() + 32);
  EXPECT_EQ(ed25519_verify(pub, v.message, s_is_l), Ed25519Status::non_canonical_s);
}

TEST_F(Ed25519Reasons, NonCanonicalEncodings) {
  // y = p (≡ 0) and y = p + 1 (≡ 1, the identity's y) are not encodings; 2^255 − 1 neither.
  for (const char* y : {"edffffffffffffffffffffffffffffffffffffffffffffffffffffffffffff7f",
                        "eeffffffffffffffffffffffffffffffffffffffffffffffffffffffffffff7f",
                        "ffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffffff"}) {
    EXPECT_EQ(ed25519_verify(from_hex(y), v.message, sig), Ed25519Status::bad_public_key) << y;
    Bytes r = sig;
    const Bytes enc = from_hex(y);
    std::copy(enc.begin(), enc.end(), r.begin());
    EXPECT_EQ(ed25519_verify(pub, v.message, r), Ed25519Status::non_canonical_r) << y;
  }
  // y = 2 is canonical but (x, 2) is on no curve point: u/v is not a square.
  EXPECT_EQ(ed25519_verify(from_hex("0200000000000000000000000000000000000000000000000000000000000000"), v.message, sig),
            Ed25519Status::bad_public_key);
  // y = 1 has x = 0 only: with the sign bit set it is "−0", not an encoding.
  EXPECT_EQ(ed25519_verify(from_hex("0100000000000000000000000000000000000000000000000000000000000080"), v.message, sig),
            Ed25519Status::bad_public_key);
}

TEST_F(Ed25519Reasons, StreamingMatchesOneShotAndNeedsStart) {
  const Rfc8032Vector big = rfc8032_vectors()[3];
  const Bytes big_pub = from_hex(big.public_key), big_sig = from_hex(big.signature);
  Ed25519Verifier verifier;
  EXPECT_EQ(verifier.finish(), Ed25519Status::not_started);
  for (std::size_t chunk : {1U, 7U, 64U, 128U, 1000U}) {
    ASSERT_EQ(verifier.start(big_pub, big_sig), Ed25519Status::ok);
    for (std::size_t at = 0; at < big.message.size(); at += chunk) {
      verifier.update(std::span<const std::uint8_t>(big.message).subspan(at, std::min(chunk, big.message.size() - at)));
    }
    EXPECT_EQ(verifier.finish(), Ed25519Status::ok) << "chunks of " << chunk;
    EXPECT_EQ(verifier.finish(), Ed25519Status::not_started) << "a verdict is given once";
  }
  // A refused start leaves nothing half-started.
  ASSERT_EQ(verifier.start(big_pub, big_sig), Ed25519Status::ok);
  EXPECT_EQ(verifier.start(big_pub, Bytes(63)), Ed25519Status::wrong_signature_length);
  EXPECT_EQ(verifier.finish(), Ed25519Status::not_started);
}

}  // namespace
}  // namespace pvg::crypto
