#pragma once
// Writing one image file (io/write.cpp). Callers go through
// writeFilesAtomic (bake/write.h), which hands this a temporary path.

#include <filesystem>
#include <string>

#include "texbake/bake.h"  // BakedImage, Metadata

namespace texbake::io {

/// Writes IMG to FILE in the format its extension names (io/formats.h, any
/// case), with METADATA as the file's attributes and the image's own
/// settings (compression level, colour space, channel names and types,
/// MIP levels). Failures throw Error(label, …).
void writeImage(const std::filesystem::path& file, const BakedImage& img, const Metadata& metadata,
                const std::string& label);

}  // namespace texbake::io
