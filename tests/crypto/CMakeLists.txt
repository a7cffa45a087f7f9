# Cryptographic primitives of the core: SHA-512, HMAC-SHA-256, Ed25519 verification.
# Known answers (FIPS 180-4, RFC 4231, RFC 8032 §7.1), every Wycheproof case of the
# shared vectors (read at run time), and OpenSSL as an independent implementation on
# random inputs.
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

pvg_add_gtest(pvg_crypto_tests
  SOURCES sha512_test.cpp hmac_sha256_test.cpp ed25519_test.cpp ed25519_openssl_test.cpp field25519_test.cpp
    wycheproof_dir.cpp
  LIBS pvg::core OpenSSL::Crypto nlohmann_json::nlohmann_json)
# The Wycheproof vectors, unchanged, with their Apache-2.0 licence (wycheproof/README.md).
set_source_files_properties(wycheproof_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  PVG_WYCHEPROOF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/wycheproof")
# The OpenSSL round trip: 10⁴ signatures in the optimised build (~6 s); under the
# sanitizers (~8× slower) 10³, which is enough to find memory and UB errors.
if(PVG_SANITIZE)
  target_compile_definitions(pvg_crypto_tests PRIVATE PVG_ED25519_RANDOM_KEYS=10)
else()
  target_compile_definitions(pvg_crypto_tests PRIVATE PVG_ED25519_RANDOM_KEYS=100)
endif()
