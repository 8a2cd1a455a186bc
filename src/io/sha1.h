#pragma once
// SHA-1 (FIPS 180-4), for the graph hash every written file records
// (texbake:graph_sha1): an identifier of the graph's bytes, not a security
// measure.

#include <cstddef>
#include <string>

namespace texbake::io {

/// The SHA-1 digest of SIZE bytes at DATA as 40 upper-case hex digits.
std::string sha1Hex(const void* data, size_t size);

}  // namespace texbake::io
