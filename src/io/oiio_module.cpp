// The module texbake-openimageio.so: OpenImageIO for the texbake program,
// which loads it on first use (oiio_loaded.cpp) and finds texbake's own
// functions in itself.

#include "io/image_library.h"

extern "C" __attribute__((visibility("default"))) texbake::io::ImageLibrary* texbake_openimageio() {
    return &texbake::io::openImageIO();
}
