#pragma once
// The texbake program's loadable modules (texbake-openimageio.so,
// texbake-serve.so): libraries with a heavy load cost (OpenImageIO's ~260
// shared libraries, cpp-httplib's OpenSSL) that only some commands need, so
// that the others never pay for them. The one place that knows where a
// module lives (the operating system's part: core/platform.h).

#include <string>

namespace texbake {

/// The function `entry` of the module `file` ("texbake-serve.so"), looked
/// for beside the program (the build tree) and then where `cmake --install`
/// puts it (TEXBAKE_MODULE_RELDIR from the program's folder: ../lib/texbake).
/// Throws Error naming the module and `neededFor` if it cannot be loaded.
void* moduleEntry(const std::string& file, const char* entry, const std::string& neededFor);

}  // namespace texbake
