# pvg_host_image: the flash image writer (guide set + URDF + parameters → image bytes),
# the controller-parameters JSON reader and the image inspector. The format itself is
# core's (pvg/image/format.hpp); this library only fills it and reads it back.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)  # Ed25519 keys and signing (src/signing.cpp)
add_library(pvg_host_image STATIC
  src/image_writer.cpp
  src/params_json.cpp
  src/image_inspect.cpp
  src/signing.cpp
)
add_library(pvg::host_image ALIAS pvg_host_image)
target_include_directories(pvg_host_image PUBLIC include)
target_link_libraries(pvg_host_image
  PUBLIC pvg::core pvg::host_model
  PRIVATE pvg::host_robot pvg::host_common nlohmann_json::nlohmann_json OpenSSL::Crypto pvg::warnings)
