// rov_firmware's version and the commit it was built from (firmware/cmake/git_version.cmake
// refreshes both at build time, so a build after a new commit names that commit).
#pragma once

namespace rov::fw {

/// The project version, e.g. "0.1.0".
const char* firmware_version();
/// `git rev-parse --short=12 HEAD` of the source tree at build time, with "-dirty" when
/// tracked files differed from it; "unknown" when the tree was not a git checkout.
const char* firmware_commit();

}  // namespace rov::fw
