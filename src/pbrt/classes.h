#pragma once
// The pbrt classes texbake reads: each texture class's parameters and how
// each may be given, the 2D mapping's parameters, the parameter types, and
// each material type's texture slots (pbrt-v3's and pbrt-v4's).

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace texbake::pbrt {

/// The parameter types pbrt's scene format declares.
const std::set<std::string>& paramTypes();

/// How a texture class's parameter may be given: a texture or a value of
/// the texture's own type (T), a float texture or float (FloatTex), or a
/// value of one type.
enum class PK { T, FloatTex, Float, Int, Bool, String, Vector };

struct ClassSpec {
    std::vector<std::pair<std::string, PK>> params;
    bool mapping2D = false;  ///< takes pbrt's 2D mapping parameters
    int only = 0;            ///< 1: float textures only, 2: spectrum only
};

/// Every texture class texbake reads, by pbrt's name.
const std::map<std::string, ClassSpec>& classes();

/// The parameters of pbrt's 2D mappings (ClassSpec::mapping2D).
const std::vector<std::pair<std::string, PK>>& mapping2DParams();

/// Each material type's texture parameters in pbrt-v`version` (3 or 4).
const std::map<std::string, std::set<std::string>>& materialSlots(int version);

}  // namespace texbake::pbrt
