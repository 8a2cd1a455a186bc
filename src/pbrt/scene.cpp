#include "pbrt/scene.h"

#include <cctype>
#include <cstring>

namespace texbake::pbrt {

const Param* find(const TextureDecl& t, const std::string& name) {
    for (auto& p : t.params)
        if (p.name == name) return &p;
    return nullptr;
}

std::string sanitize(const std::string& s, const char* keep) {
    std::string o;
    for (char c : s)
        o.push_back(std::isalnum(static_cast<unsigned char>(c)) || std::strchr(keep, c) ? c : '_');
    return o.empty() ? "_" : o;
}

fs::path resolve(const std::string& name, const fs::path& first, const fs::path& second) {
    fs::path p(name);
    if (p.is_absolute()) return p;
    std::error_code ec;
    if (fs::exists(first / p, ec) || second.empty()) return first / p;
    return second / p;
}

}  // namespace texbake::pbrt
