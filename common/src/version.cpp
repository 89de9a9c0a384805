#include "sail/common/version.h"

// Generated at each build into the build folder (cmake/SailVersion.cmake).
#include "sail_version_info.h"

namespace sail {

std::string projectVersion() { return SAIL_PROJECT_VERSION; }

std::string gitRevision() { return SAIL_GIT_REVISION; }

std::string versionString() { return projectVersion() + " (git " + gitRevision() + ")"; }

}  // namespace sail
