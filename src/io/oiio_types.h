#pragma once
// Inside the OpenImageIO part of src/io only: DType <-> TypeDesc, and the
// writer and contact sheet behind openImageIO().

#include <OpenImageIO/typedesc.h>

#include "texbake/image.h"

namespace texbake::io {

inline OIIO::TypeDesc oiioType(DType d) {
    switch (d) {
        case DType::UInt8: return OIIO::TypeDesc::UINT8;
        case DType::UInt16: return OIIO::TypeDesc::UINT16;
        case DType::Half: return OIIO::TypeDesc::HALF;
        case DType::Float: return OIIO::TypeDesc::FLOAT;
    }
    return OIIO::TypeDesc::UINT8;
}

/// The DType a file's samples are read as: its own where texbake has it,
/// else float.
inline DType dtypeOf(OIIO::TypeDesc t) {
    if (t == OIIO::TypeDesc::UINT8) return DType::UInt8;
    if (t == OIIO::TypeDesc::UINT16) return DType::UInt16;
    if (t == OIIO::TypeDesc::HALF) return DType::Half;
    return DType::Float;
}

}  // namespace texbake::io

#include <filesystem>
#include <string>
#include <vector>

#include "texbake/image.h"
#include "io/contact_sheet.h"

namespace texbake::io {

/// OpenImageIO's writer and contact sheet (oiio_write.cpp, oiio_sheet.cpp),
/// behind openImageIO().
void oiioWrite(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
               const Metadata& metadata, const std::string& label);
void oiioContactSheet(const std::filesystem::path& file, const std::string& label, int width, int height, int cellW,
                      int cellH, const std::vector<SheetCell>& cells);

}  // namespace texbake::io
