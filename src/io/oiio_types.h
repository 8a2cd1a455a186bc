#pragma once
// DType <-> OpenImageIO's TypeDesc, for the files texbake writes and reads.

#include <OpenImageIO/typedesc.h>

#include "texbake/graph.h"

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
