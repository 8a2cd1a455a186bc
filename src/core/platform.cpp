// Linux: the program's path from /proc/self/exe, modules with dlopen.

#include "core/platform.h"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>

namespace texbake::platform {

std::filesystem::path programFolder() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return {};
    return std::filesystem::path(std::string(buf, size_t(n))).parent_path();
}

void* moduleFunction(const std::filesystem::path& file, const char* entry, std::string& error) {
    void* handle = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
        const char* e = ::dlerror();
        error = "cannot load " + file.string() + ": " + (e ? e : "unknown error");
        return nullptr;
    }
    void* f = ::dlsym(handle, entry);
    if (!f) error = file.string() + " has no " + entry + "(): not texbake's module";
    return f;
}

}  // namespace texbake::platform
