// texbake::texbake, the library other programs link: OpenImageIO linked in.

#include "io/image_library.h"

namespace texbake::io {

ImageLibrary& imageLibrary() { return openImageIO(); }

}  // namespace texbake::io
