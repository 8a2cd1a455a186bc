#pragma once
// Writing one image file (io/write.cpp). Callers go through
// writeFilesAtomic (core/atomic_files.h), which hands this a temporary path.

#include <ctime>
#include <filesystem>
#include <string>

#include "texbake/image.h"  // BakedImage, Metadata

namespace texbake::io {

/// Writes IMG to FILE in the format its extension names (io/formats.h, any
/// case), with METADATA as the file's attributes, the image's channel names
/// and types, and OPTIONS (compression level, colour space, MIP levels).
/// Failures throw Error(label, …).
void writeImage(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
                const Metadata& metadata, const std::string& label);

/// Files carry no wall-clock time, so the same graph gives the same bytes;
/// SOURCE_DATE_EPOCH (the reproducible-builds convention: seconds since
/// 1970) sets one. The time it names in UTC, or false when it is unset or
/// not a whole number.
bool sourceDate(std::tm& utc);
/// That time as "YYYY:MM:DD HH:MM:SS" (TIFF's and EXR's capDate form), or "".
std::string sourceDateText();

}  // namespace texbake::io
