#include "version.hpp"

#include "rov_firmware_version.h"  // generated in the build tree

namespace rov::fw {

const char* firmware_version() { return ROV_FIRMWARE_VERSION; }
const char* firmware_commit() { return ROV_FIRMWARE_COMMIT; }

}  // namespace rov::fw
