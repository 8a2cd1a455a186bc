// Finding and opening the program's modules (module_loader.h).

#include "cli/module_loader.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <filesystem>

#include "texbake/error.h"

namespace texbake {

namespace {

std::filesystem::path programFolder() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return {};
    return std::filesystem::path(std::string(buf, size_t(n))).parent_path();
}

}  // namespace

void* moduleEntry(const std::string& file, const char* entry, const std::string& neededFor) {
    const std::filesystem::path dir = programFolder();
    std::string tried;
    for (const std::filesystem::path& candidate : {dir / file, dir / TEXBAKE_MODULE_RELDIR / file}) {
        std::error_code ec;
        if (!std::filesystem::exists(candidate, ec)) {
            tried += (tried.empty() ? "" : ", ") + candidate.lexically_normal().string();
            continue;
        }
        void* handle = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            const char* e = ::dlerror();
            throw Error(file, "cannot load " + candidate.string() + ": " + (e ? e : "unknown error"));
        }
        void* f = ::dlsym(handle, entry);
        if (!f) throw Error(file, candidate.string() + " has no " + entry + "(): not texbake's module");
        return f;
    }
    throw Error(file, "not found (looked for " + tried + "); " + neededFor + " need it: reinstall texbake (cmake --install)");
}

}  // namespace texbake
