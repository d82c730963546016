# Configuration files (TOML via toml++, header-only, exceptions off): vehicle descriptions
# now, the firmware configuration later. Start-up code only.
add_library(rov_config STATIC src/toml_reader.cpp src/vehicle.cpp src/six_dof.cpp)
target_include_directories(rov_config PUBLIC include)
target_link_libraries(rov_config PUBLIC rov_core PRIVATE rov_warnings)
# Header-only with exceptions off: parse errors come back as values. (The Debian
# package also ships a compiled library built with exceptions; we do not link it.)
target_compile_definitions(rov_config PUBLIC TOML_HEADER_ONLY=1 TOML_EXCEPTIONS=0)
