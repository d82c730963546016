# Header-only toml++ for cross builds (see toolchains/debian-cross-linux.cmake): the headers
# of Debian's libtomlplusplus-dev in /usr/include are architecture-independent; no library.
find_path(TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h)
if(NOT TOMLPLUSPLUS_INCLUDE_DIR)
  set(tomlplusplus_FOUND FALSE)
  set(tomlplusplus_NOT_FOUND_MESSAGE "toml++/toml.h not found (apt-get install libtomlplusplus-dev)")
  return()
endif()
if(NOT TARGET tomlplusplus::tomlplusplus)
  add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
  set_target_properties(tomlplusplus::tomlplusplus PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${TOMLPLUSPLUS_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "TOML_HEADER_ONLY=1")
endif()
