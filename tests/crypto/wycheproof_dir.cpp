#include "test_bytes.hpp"

namespace pvg::crypto::test {

const char* wycheproof_dir() noexcept { return PVG_WYCHEPROOF_DIR; }

}  // namespace pvg::crypto::test
