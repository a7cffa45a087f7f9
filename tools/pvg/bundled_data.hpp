// The bundled data of the source tree (host/data): the defaults of --urdf, --eds,
// --guides and --demos. One file knows the absolute path (bundled_data.cpp), so that the
// other files' compile lines are the same in every clone and reuse the compiler cache.
#pragma once

#include <string>

namespace pvg::cli {

std::string bundled_data(const std::string& relative);  // "robots/panda_like.urdf" → its path

}  // namespace pvg::cli
