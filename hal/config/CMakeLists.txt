# Configuration files (TOML via toml++, header-only, exceptions off): vehicle descriptions
# now, the firmware configuration later. Start-up code only.
find_package(tomlplusplus REQUIRED)
add_library(rov_config STATIC src/toml_reader.cpp src/vehicle.cpp)
target_include_directories(rov_config PUBLIC include)
target_link_libraries(rov_config PUBLIC rov_core PRIVATE tomlplusplus::tomlplusplus rov_warnings)
