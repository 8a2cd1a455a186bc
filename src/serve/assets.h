#pragma once
// The page's files, embedded in the program at build time from
// src/serve/page/ (cmake/embed_assets.cmake): the page needs no network and
// no file at run time.

#include <cstddef>
#include <vector>

namespace texbake::serve {

struct Asset {
    const char* path;           ///< as requested, without the leading /: "index.html", "app.js"
    const char* type;           ///< its Content-Type
    const unsigned char* data;
    size_t size;
};

const std::vector<Asset>& assets();

}  // namespace texbake::serve
