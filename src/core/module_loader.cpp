// Finding and opening the program's modules (module_loader.h).

#include "core/module_loader.h"

#include <filesystem>

#include "core/platform.h"
#include "texbake/error.h"

namespace texbake {

void* moduleEntry(const std::string& file, const char* entry, const std::string& neededFor) {
    const std::filesystem::path dir = platform::programFolder();
    std::string tried;
    for (const std::filesystem::path& candidate : {dir / file, dir / TEXBAKE_MODULE_RELDIR / file}) {
        std::error_code ec;
        if (!std::filesystem::exists(candidate, ec)) {
            tried += (tried.empty() ? "" : ", ") + candidate.lexically_normal().string();
            continue;
        }
        std::string error;
        void* f = platform::moduleFunction(candidate, entry, error);
        if (!f) throw Error(file, error);
        return f;
    }
    throw Error(file, "not found (looked for " + tried + "); " + neededFor + " need it: reinstall texbake (cmake --install)");
}

}  // namespace texbake
