// Where the bundled data is (host/data of the source tree), for the tests.
// A function, not a macro in every test's command line: the path is absolute, and a
// macro holding it made every test file's compile line differ between two clones, so
// that no clone could reuse another's compiler cache (ccache's base dir rewrites paths
// in options, not in macro values). Only the one file that defines this sees the path.
#pragma once

#include <string>

namespace pvg::test {

const char* data_dir() noexcept;  // no trailing slash

// A file of the bundled data: data_path("robots/panda_like.urdf").
std::string data_path(const std::string& relative);

}  // namespace pvg::test
