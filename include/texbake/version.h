#pragma once

namespace texbake {

/// texbake's version, e.g. "0.1.0".
const char* version();

}  // namespace texbake
