#pragma once
// A pbrt scene as the reading phase leaves it (pbrt/reader.h) and the
// conversion reads it (pbrt/convert.h): the declared textures, materials
// and the shapes' uses of them, each with where it was written.

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "pbrt/lexer.h"
#include "pbrt/matrix.h"

namespace texbake::pbrt {

namespace fs = std::filesystem;

/// One "TYPE NAME" parameter and its values (one kind of value each).
struct Param {
    std::string type, name;
    Loc loc;
    std::vector<double> nums;
    std::vector<std::string> strs;
    std::vector<bool> bools;
    size_t ref = 0;  ///< for "texture": the declaration it names
    size_t count() const { return nums.size() + strs.size() + bools.size(); }
};

/// A Texture directive: its class, parameters and transform.
struct TextureDecl {
    std::string name, cls;
    bool isFloat = false;
    std::vector<Param> params;
    Transform ctm;
    Loc loc;
};

/// A Material or MakeNamedMaterial: its texture slots, each a texture declaration.
struct MaterialDecl {
    std::string name, type;
    Loc loc;
    std::vector<std::pair<std::string, size_t>> slots;  ///< slot name, texture declaration
    std::vector<Loc> slotLocs;                          ///< where each slot's parameter is
    Loc typeLoc;                                        ///< where the type is written
    /// pbrt-v4's "string normalmap": the file as written, as resolved, and where.
    std::string normalMap;
    fs::path normalMapPath;
    Loc normalMapLoc;
};

/// A Shape as far as the surface choice needs it.
struct ShapeUse {
    std::string type, material;
    double radius = 1, zmin = -1, zmax = 1, phimax = 360;
    bool zminGiven = false, zmaxGiven = false, inObject = false;
    Transform ctm;
    Loc loc;
};

/// A shape's "texture alpha" or "texture shadowalpha".
struct ShapeTexture {
    std::string shape, slot;  ///< "sphere3", "alpha"
    size_t texture;
};

/// What reading a scene's files leaves for the conversion.
struct SceneFile {
    std::vector<TextureDecl> textures;
    std::map<std::string, size_t> byName;  ///< a name's last declaration
    std::vector<MaterialDecl> materials;
    std::vector<ShapeTexture> shapeTextures;
    std::vector<ShapeUse> shapeUses;
    std::vector<std::string> notes;  ///< what reading noted (a parameter given twice), in order
    bool sawWorldEnd = false;        ///< pbrt-v3's WorldEnd: the file is read as pbrt-v3
};

/// `t`'s parameter `name`, or null.
const Param* find(const TextureDecl& t, const std::string& name);

/// `s` with every character but letters, digits and `keep` as '_' ("_" for "").
std::string sanitize(const std::string& s, const char* keep);

/// A file name as pbrt looks for it: absolute as given, else in `first`,
/// else (where it is not there and `second` is given) in `second`.
fs::path resolve(const std::string& name, const fs::path& first, const fs::path& second);

}  // namespace texbake::pbrt
