#include "bundled_data.hpp"

namespace pvg::cli {

std::string bundled_data(const std::string& relative) { return std::string(PVG_DATA_DIR) + "/" + relative; }

}  // namespace pvg::cli
