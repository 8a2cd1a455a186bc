// The texbake program's image library: the module texbake-openimageio.so,
// loaded the first time a file needs it (core/module_loader.h).

#include <mutex>
#include <string>

#include "core/module_loader.h"
#include "io/image_library.h"
#include "texbake/error.h"

namespace texbake::io {

ImageLibrary& imageLibrary() {
    static std::once_flag once;
    static ImageLibrary* library = nullptr;
    static std::string problem;
    std::call_once(once, [] {
        try {
            using Entry = ImageLibrary* (*)();
            library = reinterpret_cast<Entry>(moduleEntry("texbake-openimageio.so", "texbake_openimageio",
                                                          "EXR, TIFF, JPEG, HDR and .tx files and sheet"))();
        } catch (const Error& e) {
            problem = e.message();
        }
    });
    if (!library) throw Error("texbake-openimageio.so", problem);
    return *library;
}

}  // namespace texbake::io
