// The texbake program's image library: the module texbake-openimageio.so,
// loaded the first time a file needs it. It is looked for beside the
// program (the build tree) and then where `cmake --install` puts it
// (TEXBAKE_MODULE_RELDIR from the program's folder: ../lib/texbake).

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <mutex>
#include <string>

#include "texbake/error.h"
#include "io/image_library.h"

namespace texbake::io {

namespace {

std::filesystem::path programFolder() {
    char buf[PATH_MAX];
    const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) return {};
    return std::filesystem::path(std::string(buf, size_t(n))).parent_path();
}

}  // namespace

ImageLibrary& imageLibrary() {
    static std::once_flag once;
    static ImageLibrary* library = nullptr;
    static std::string problem;
    std::call_once(once, [] {
        const std::filesystem::path dir = programFolder();
        const char* name = "texbake-openimageio.so";
        std::string tried;
        for (const std::filesystem::path& candidate : {dir / name, dir / TEXBAKE_MODULE_RELDIR / name}) {
            std::error_code ec;
            if (!std::filesystem::exists(candidate, ec)) {
                tried += (tried.empty() ? "" : ", ") + candidate.lexically_normal().string();
                continue;
            }
            void* handle = ::dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                const char* e = ::dlerror();
                problem = "cannot load " + candidate.string() + ": " + (e ? e : "unknown error");
                return;
            }
            using Entry = ImageLibrary* (*)();
            auto entry = reinterpret_cast<Entry>(::dlsym(handle, "texbake_openimageio"));
            if (!entry) {
                problem = candidate.string() + " has no texbake_openimageio(): not texbake's module";
                return;
            }
            library = entry();
            return;
        }
        problem = "not found (looked for " + tried +
                  "); EXR, TIFF, JPEG, HDR and .tx files and sheet need it: reinstall texbake (cmake --install)";
    });
    if (!library) throw Error("texbake-openimageio.so", problem);
    return *library;
}

}  // namespace texbake::io
