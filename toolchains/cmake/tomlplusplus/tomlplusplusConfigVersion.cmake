# Version of the toml++ headers, read from toml++/impl/version.h (TOML_LIB_MAJOR/MINOR/PATCH).
find_path(TOMLPLUSPLUS_INCLUDE_DIR toml++/toml.h)
set(PACKAGE_VERSION "0")
if(TOMLPLUSPLUS_INCLUDE_DIR AND EXISTS "${TOMLPLUSPLUS_INCLUDE_DIR}/toml++/impl/version.h")
  file(STRINGS "${TOMLPLUSPLUS_INCLUDE_DIR}/toml++/impl/version.h" _toml_ver
       REGEX "^#define TOML_LIB_(MAJOR|MINOR|PATCH) [0-9]+")
  string(REGEX REPLACE ".*MAJOR ([0-9]+).*MINOR ([0-9]+).*PATCH ([0-9]+).*" "\\1.\\2.\\3"
         PACKAGE_VERSION "${_toml_ver}")
endif()
# Same rule as Debian's own config (AnyNewerVersion: any version >= the requested one).
set(PACKAGE_VERSION_COMPATIBLE FALSE)
if(NOT PACKAGE_VERSION VERSION_LESS PACKAGE_FIND_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
  if(PACKAGE_VERSION VERSION_EQUAL PACKAGE_FIND_VERSION)
    set(PACKAGE_VERSION_EXACT TRUE)
  endif()
endif()
