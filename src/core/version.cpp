#include "texbake/version.h"

namespace texbake {

// From CMakeLists.txt's project(VERSION), so the library, the executable
// and the installed package agree.
const char* version() { return TEXBAKE_VERSION; }

}  // namespace texbake
