#pragma once
// The graph format's fixed vocabulary (docs/graph-format.md): the keys each
// object of the format takes and the choices of its enumerated values.
// graph.cpp and outputs.cpp check graphs against these lists and texbake
// schema writes its properties from them (a key without a schema there is an
// error), so the two cannot drift. Nodes' own keys are the registry's.

#include <algorithm>
#include <string>
#include <vector>

#include "texbake/scene.h"

namespace texbake::format {

using Words = std::vector<std::string>;

/// The top-level object.
inline const Words kTopLevelKeys = {"version", "description", "resolution", "surface",
                                    "camera",  "background",  "nodes",      "outputs"};

/// "surface": a shape's name, the Shape it is, and the keys a surface of
/// that shape takes.
struct ShapeKeys {
    std::string shape;
    Shape kind;
    Words keys;
};
inline const std::vector<ShapeKeys> kShapes = {
    {"plane", Shape::Plane, {"shape", "outline"}},
    {"sphere", Shape::Sphere, {"shape", "radius", "outline"}},
    {"cylinder", Shape::Cylinder, {"shape", "radius", "zmin", "zmax", "outline"}},
};
/// Every key of a surface (the shapes' lists merged, the widest first).
inline Words surfaceKeys() {
    Words all;
    for (auto s = kShapes.rbegin(); s != kShapes.rend(); ++s)
        for (const std::string& k : s->keys)
            if (std::find(all.begin(), all.end(), k) == all.end()) all.push_back(k);
    return all;
}
inline Words shapeNames() {
    Words names;
    for (const ShapeKeys& s : kShapes) names.push_back(s.shape);
    return names;
}
inline const Words kOutlines = {"smooth", "hard"};

/// "a, b, c": the choices as an error message lists them.
inline std::string joinWords(const Words& words) {
    std::string s;
    for (const std::string& w : words) s += (s.empty() ? "" : ", ") + w;
    return s;
}

/// "camera".
inline const Words kCameraKeys = {"type", "eye", "look_at", "up", "fov"};
inline const Words kCameraTypes = {"perspective"};

/// An entry of "outputs" (its channels and layers entries below).
inline const Words kOutputKeys = {"node", "channels", "layers", "file", "encoding", "dtype", "compression", "mipmap", "wrap"};
inline const Words kEncodings = {"sRGB", "linear"};
inline const Words kWraps = {"periodic", "clamp", "black", "mirror"};
inline const Words kChannelKeys = {"node", "name"};
inline const Words kLayerKeys = {"node", "dtype"};
inline const Words kLayerDTypes = {"half", "float"};

}  // namespace texbake::format
