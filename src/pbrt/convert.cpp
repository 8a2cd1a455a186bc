#include "pbrt/convert.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "texbake/error.h"

namespace texbake::pbrt {

namespace {

json zeroOf(const TextureDecl& t) { return t.isFloat ? json(0.0) : json::array({0, 0, 0}); }
json oneOf(const TextureDecl& t) { return t.isFloat ? json(1.0) : json::array({1, 1, 1}); }

}  // namespace

Converter::Converter(SceneFile scene, const PbrtImportOptions& o, fs::path sceneDir)
    : scene_(std::move(scene)), opt_(o), sceneDir_(std::move(sceneDir)), nodeOf_(scene_.textures.size()) {
    noteSeen_.insert(scene_.notes.begin(), scene_.notes.end());
}

void Converter::note(const std::string& n) {
    if (noteSeen_.insert(n).second) scene_.notes.push_back(n);
}

std::string Converter::uniqueNode(const std::string& base) {
    std::string n = sanitize(base, "_-");
    for (int k = 2; usedNodes_.count(n); ++k) n = sanitize(base, "_-") + "-" + std::to_string(k);
    usedNodes_.insert(n);
    return n;
}

fs::path Converter::forGraph(const fs::path& img) const {
    const fs::path base = opt_.graphDir.empty() ? sceneDir_ : opt_.graphDir;
    std::error_code ec;
    fs::path rel = fs::relative(fs::absolute(img, ec), fs::absolute(base.empty() ? "." : base, ec), ec);
    if (ec || rel.empty()) rel = fs::absolute(img, ec);
    return rel;
}

void Converter::checkMaterials() const {
    const auto& known = materialSlots(version_);
    const std::string v = "pbrt-v" + std::to_string(version_);
    for (const MaterialDecl& m : scene_.materials) {
        const std::string where = "material \"" + m.name + "\"";
        auto it = known.find(m.type);
        if (it == known.end()) {
            std::vector<std::string> types;
            for (auto& [t, slots] : known)
                if (!t.empty()) types.push_back(t);
            const auto& other = materialSlots(version_ >= 4 ? 3 : 4);
            std::string hint = didYouMean(m.type, types);
            if (hint.empty() && other.count(m.type))
                hint = version_ >= 4 ? " (a pbrt-v3 material; texbake reads a file as pbrt-v3 when it has WorldEnd)"
                                     : " (a pbrt-v4 material; a pbrt-v3 file has WorldEnd)";
            throw Error(m.typeLoc.at(), where + ": unknown " + v + " material type \"" + m.type + "\"" + hint);
        }
        for (size_t k = 0; k < m.slots.size(); ++k) {
            const std::string& slot = m.slots[k].first;
            if (it->second.count(slot)) continue;
            std::vector<std::string> names(it->second.begin(), it->second.end());
            std::string hint = names.empty() ? std::string(" (it takes none)") : didYouMean(slot, names);
            if (hint.empty()) {
                hint = " (its texture parameters:";
                for (const std::string& n : names) hint += " " + n;
                hint += ")";
            }
            throw Error(m.slotLocs[k].at(), where + ": " + v + "'s \"" + m.type +
                                                "\" material has no texture parameter \"" + slot + "\"" + hint);
        }
    }
}

json Converter::value(const TextureDecl& t, const std::string& name, PK kind, const json& def, json& nodes) {
    const Param* p = find(t, name);
    if (!p) return def;
    switch (kind) {
        case PK::T:
        case PK::FloatTex:
            if (p->type == "texture") return nodeFor(p->ref, nodes);
            if (p->nums.size() == 1) return p->nums[0];
            return json::array({p->nums[0], p->nums[1], p->nums[2]});
        case PK::Float: return p->nums[0];
        case PK::Int: return int(p->nums[0]);
        case PK::Bool: return bool(p->bools[0]);
        case PK::String: return p->strs[0];
        case PK::Vector: return json::array({p->nums[0], p->nums[1], p->nums[2]});
    }
    return def;
}

namespace {

json matrixJson(const Transform& m) {
    json a = json::array();
    for (double x : m.m) a.push_back(x);
    return a;
}

}  // namespace

json Converter::mapping2D(const TextureDecl& t) {
    const Param* mp = find(t, "mapping");
    const std::string kind = mp ? mp->strs[0] : "uv";
    json m = {{"type", "mapping"}, {"kind", kind}};
    auto num = [&](const char* n, double def) {
        const Param* p = find(t, n);
        return p ? p->nums[0] : def;
    };
    auto vec = [&](const char* n, std::array<double, 3> def) {
        const Param* p = find(t, n);
        return p ? std::array<double, 3>{p->nums[0], p->nums[1], p->nums[2]} : def;
    };
    if (kind == "uv") {
        for (const char* k : {"uscale", "vscale", "udelta", "vdelta"})
            if (find(t, k)) m[k] = num(k, 0);
        return m;  // (u, v): the transform plays no part
    }
    projected_.push_back(t.name + " (" + kind + ")");
    // Spherical, cylindrical and pbrt-v4's planar map the texture-space point.
    Transform texFromWorld = Transform{};
    if ((kind != "planar" || version_ >= 4) && !t.ctm.inverse(texFromWorld))
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": its transform is singular (a Scale by 0?)");
    texFromWorld = texFromWorld * objectToWorld_;  // baked over an analytic shape: its points in world space
    if (kind == "spherical" || kind == "cylindrical") {
        if (!texFromWorld.isIdentity()) m["transform"] = json::array({{{"matrix", matrixJson(texFromWorld)}}});
    } else {  // planar
        std::array<double, 3> v1 = vec("v1", {1, 0, 0}), v2 = vec("v2", {0, 1, 0});
        double du = num("udelta", 0), dv = num("vdelta", 0);
        // pbrt-v4 maps the texture-space point: v·(A p + b) = (Aᵀv)·p + v·b;
        // pbrt-v3 the world-space point (texFromWorld is then the analytic
        // shape's object-to-world alone, identity on the flat square).
        {
            auto apply = [&](std::array<double, 3>& v, double& delta) {
                std::array<double, 3> w{};
                for (int j = 0; j < 3; ++j)
                    for (int k = 0; k < 3; ++k) w[size_t(j)] += texFromWorld.at(k, j) * v[size_t(k)];
                for (int k = 0; k < 3; ++k) delta += v[size_t(k)] * texFromWorld.at(k, 3);
                v = w;
            };
            apply(v1, du);
            apply(v2, dv);
        }
        m["v1"] = v1;
        m["v2"] = v2;
        m["udelta"] = du;
        m["vdelta"] = dv;
    }
    return m;
}

json Converter::mapping3D(const TextureDecl& t) {
    projected_.push_back(t.name + " (3D)");
    Transform m = t.ctm;
    if (version_ >= 4 && !t.ctm.inverse(m))
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": its transform is singular (a Scale by 0?)");
    if (m.at(3, 0) != 0 || m.at(3, 1) != 0 || m.at(3, 2) != 0 || m.at(3, 3) != 1)
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": its transform is projective; texbake's texture spaces are affine");
    m = m * objectToWorld_;  // baked over an analytic shape: its points in world space
    json j = {{"type", "mapping"}, {"kind", "solid"}};
    if (!m.isIdentity()) j["transform"] = json::array({{{"matrix", matrixJson(m)}}});
    return j;
}

// ---------------------------------------------------------------- the converter table

const std::map<std::string, Converter::ClassConverter>& Converter::converters() {
    static const std::map<std::string, ClassConverter> table = {
        {"constant", &Converter::constantNode},  {"scale", &Converter::scaleNode},
        {"mix", &Converter::mixNode},            {"directionmix", &Converter::directionmixNode},
        {"bilerp", &Converter::bilerpNode},      {"checkerboard", &Converter::checkerboardNode},
        {"dots", &Converter::dotsNode},          {"fbm", &Converter::noiseNode},
        {"wrinkled", &Converter::noiseNode},     {"windy", &Converter::windyNode},
        {"marble", &Converter::marbleNode},      {"uv", &Converter::uvNode},
        {"imagemap", &Converter::imagemapNode},
    };
    return table;
}

/// Texture `index`'s node (converted on its first use, its inputs first).
std::string Converter::nodeFor(size_t index, json& nodes) {
    if (!nodeOf_[index].empty()) return nodeOf_[index];
    const TextureDecl& t = scene_.textures[index];
    struct Depth {
        int& d;
        explicit Depth(int& x) : d(++x) {}
        ~Depth() { --d; }
    } depth(nesting_);
    if (nesting_ > 256) throw Error(t.loc.at(), "Texture \"" + t.name + "\": textures nest more than 256 deep");
    auto row = converters().find(t.cls);
    if (row == converters().end())  // the reader's checks let through only classes in the table
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": texbake has no converter for class \"" + t.cls + "\"");
    json n = (this->*(row->second))(t, nodes);
    if (n.contains("mapping") && (n["mapping"] == json{{"type", "mapping"}, {"kind", "uv"}} ||
                                   n["mapping"] == json{{"type", "mapping"}, {"kind", "solid"}}))
        n.erase("mapping");  // the default mapping
    const std::string name = uniqueNode(t.name);
    nodeOf_[index] = name;
    nodes[name] = std::move(n);
    return name;
}

json Converter::constantNode(const TextureDecl& t, json& nodes) {
    json n;
    n = {{"type", "constant"}, {"value", tex(t, "value", oneOf(t), nodes)}};
    return n;
}

json Converter::scaleNode(const TextureDecl& t, json& nodes) {
    json n;
    if (find(t, "tex") || find(t, "scale"))  // pbrt-v4
        n = {{"type", "scale"}, {"tex1", tex(t, "tex", oneOf(t), nodes)}, {"tex2", value(t, "scale", PK::FloatTex, 1.0, nodes)}};
    else
        n = {{"type", "scale"}, {"tex1", tex(t, "tex1", oneOf(t), nodes)}, {"tex2", tex(t, "tex2", oneOf(t), nodes)}};
    return n;
}

json Converter::mixNode(const TextureDecl& t, json& nodes) {
    json n;
    n = {{"type", "mix"}, {"tex1", tex(t, "tex1", zeroOf(t), nodes)}, {"tex2", tex(t, "tex2", oneOf(t), nodes)},
         {"amount", value(t, "amount", PK::FloatTex, 0.5, nodes)}};
    return n;
}

json Converter::directionmixNode(const TextureDecl& t, json& nodes) {
    json n;
    // pbrt-v4: dir is in the texture's space; renderFromTexture takes it to the surface's.
    std::array<double, 3> d{0, 1, 0};
    if (const Param* p = find(t, "dir")) d = {p->nums[0], p->nums[1], p->nums[2]};
    std::array<double, 3> w{};
    for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) w[size_t(j)] += t.ctm.at(j, k) * d[size_t(k)];
    if (!(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > 0))
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": dir becomes the zero vector in world space");
    if (!objectToWorld_.isIdentity()) {  // into the shape's space: Lᵀw, L a similarity (s·R), so the direction R⁻¹w
        std::array<double, 3> o{};
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) o[size_t(j)] += objectToWorld_.at(k, j) * w[size_t(k)];
        w = o;
    }
    n = {{"type", "directionmix"}, {"tex1", tex(t, "tex1", zeroOf(t), nodes)}, {"tex2", tex(t, "tex2", oneOf(t), nodes)}, {"dir", w}};
    return n;
}

json Converter::bilerpNode(const TextureDecl& t, json& nodes) {
    json n;
    n = {{"type", "bilerp"}, {"mapping", mapping2D(t)}, {"v00", tex(t, "v00", zeroOf(t), nodes)}, {"v01", tex(t, "v01", oneOf(t), nodes)},
         {"v10", tex(t, "v10", zeroOf(t), nodes)}, {"v11", tex(t, "v11", oneOf(t), nodes)}};
    return n;
}

json Converter::checkerboardNode(const TextureDecl& t, json& nodes) {
    json n;
    const Param* dim = find(t, "dimension");
    const bool three = dim && dim->nums[0] == 3;
    n = {{"type", "checkerboard"}, {"tex1", tex(t, "tex1", oneOf(t), nodes)}, {"tex2", tex(t, "tex2", zeroOf(t), nodes)}};
    if (three) {
        // pbrt point-samples its 3D checkerboard (no antialiasing).
        n["dimension"] = 3;
        n["mapping"] = mapping3D(t);
        n["aamode"] = "none";
    } else {
        n["mapping"] = mapping2D(t);
        const Param* aa = find(t, "aamode");
        n["aamode"] = aa ? aa->strs[0] : "closedform";
        if (version_ >= 4 && n["aamode"] == "closedform")
            note("pbrt-v4 filters its 2D checkerboard with a tent over the footprint; the graph uses texbake's "
                 "closed form (the exact box over the pixel's parallelogram footprint)");
    }
    return n;
}

json Converter::dotsNode(const TextureDecl& t, json& nodes) {
    json n;
    n = {{"type", "dots"}, {"mapping", mapping2D(t)}, {"variant", "pbrt"},
         {"inside", tex(t, "outside", zeroOf(t), nodes)}, {"outside", tex(t, "inside", oneOf(t), nodes)}};
    note("pbrt's dots draw the texture named \"inside\" between the dots and \"outside\" in them (pbrt passes "
         "them to its constructor swapped); the graph's dots reproduce what pbrt draws");
    return n;
}

json Converter::noiseNode(const TextureDecl& t, json& nodes) {
    json n;
    n = {{"type", t.cls}, {"mapping", mapping3D(t)}, {"variant", "pbrt"}, {"octaves", value(t, "octaves", PK::Int, 8, nodes)},
         {"roughness", num(t, "roughness", 0.5, nodes)}};
    return n;
}

json Converter::windyNode(const TextureDecl& t, json&) {
    json n;
    n = {{"type", "windy"}, {"mapping", mapping3D(t)}, {"variant", "pbrt"}};
    return n;
}

json Converter::marbleNode(const TextureDecl& t, json& nodes) {
    json n;
    n = {{"type", "marble"}, {"mapping", mapping3D(t)}, {"variant", "pbrt"}, {"octaves", value(t, "octaves", PK::Int, 8, nodes)},
         {"roughness", num(t, "roughness", 0.5, nodes)}, {"scale", num(t, "scale", 1, nodes)}, {"variation", num(t, "variation", 0.2, nodes)}};
    return n;
}

json Converter::uvNode(const TextureDecl& t, json&) {
    json n;
    n = {{"type", "uv"}, {"mapping", mapping2D(t)}};
    return n;
}

json Converter::imagemapNode(const TextureDecl& t, json& nodes) {
    json n;
    const Param* fp = find(t, "filename");
    fs::path img = resolve(fp->strs[0], sceneDir_, fs::path(t.loc.file).parent_path());
    const fs::path rel = forGraph(img);
    std::string filter;
    if (const Param* p = find(t, "filter")) filter = p->strs[0] == "EWA" ? "ewa" : p->strs[0];
    else if (version_ >= 4) filter = "bilinear";  // pbrt-v4's default
    else filter = find(t, "trilinear") && find(t, "trilinear")->bools[0] ? "trilinear" : "ewa";
    n = {{"type", "image"}, {"mapping", mapping2D(t)}, {"filename", rel.generic_string()}, {"filter", filter}};
    // A float texture takes one value from whatever the file holds, as
    // each pbrt reads it: pbrt-v4's point and EWA lookups channel 0, its
    // bilinear and trilinear the mean of R, G, B (an RGBA file's alpha
    // unless it is 1 everywhere); pbrt-v3 the luminance at load.
    if (t.isFloat)
        n["channel"] = version_ < 4 ? "luminance" : filter == "point" || filter == "ewa" ? "r" : "mean-or-alpha";
    // pbrt's own MIP level for point, bilinear and trilinear (2·the
    // largest derivative; texbake's default reads the finest level for
    // point and bilinear, and drops the 2 for trilinear).
    if (filter != "ewa") n["level"] = version_ < 4 ? "pbrt-v3" : "pbrt-v4";
    for (const char* k : {"maxanisotropy", "scale"})
        if (find(t, k)) n[k] = num(t, k, 0, nodes);
    if (find(t, "invert")) n["invert"] = value(t, "invert", PK::Bool, false, nodes);
    if (const Param* p = find(t, "wrap")) n["wrap"] = p->strs[0];
    if (const Param* p = find(t, "encoding")) {
        n["encoding"] = p->strs[0];
    } else if (const Param* g = find(t, "gamma")) {
        n["encoding"] = g->bools[0] ? "sRGB" : "linear";
    } else {
        // pbrt's default is by extension, not bit depth: sRGB for PNG (and
        // pbrt-v3's TGA), linear for everything else — also for a 16-bit
        // PNG, and an 8-bit TIFF, where texbake's own default differs.
        std::string ext = img.extension().string();
        for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
        n["encoding"] = ext == ".png" || (version_ < 4 && ext == ".tga") ? "sRGB" : "linear";
    }
    return n;
}

// ---------------------------------------------------------------- the graph

/// The materials to bake: every one, or those named (each must exist).
std::vector<const MaterialDecl*> Converter::chooseMaterials() const {
    std::vector<const MaterialDecl*> chosen;
    if (opt_.materials.empty()) {
        for (auto& m : scene_.materials) chosen.push_back(&m);
    } else {
        std::vector<std::string> names;
        for (auto& m : scene_.materials) names.push_back(m.name);
        for (const std::string& want : opt_.materials) {
            auto it = std::find_if(scene_.materials.begin(), scene_.materials.end(), [&](auto& m) { return m.name == want; });
            if (it == scene_.materials.end())
                throw Error(option("material", want), "the scene has no material of that name" +
                                                      didYouMean(want, names));
            chosen.push_back(&*it);
        }
    }
    return chosen;
}

json Converter::chooseSurface(const std::vector<const MaterialDecl*>& chosen, std::string& note) {
    // The surface: where every shape that wears a chosen material is one
    // and the same full sphere or cylinder (its transform a similarity, not
    // placed by an object instance), the graph bakes over that shape's
    // (u, v) — what pbrt shades — and the textures' maps see its points in
    // world space; anywhere else, the flat square.
    json surface;
    std::set<std::string> wanted;
    for (const MaterialDecl* m : chosen) wanted.insert(m->name);
    std::vector<const ShapeUse*> uses;
    for (const ShapeUse& u : scene_.shapeUses)
        if (wanted.count(u.material)) uses.push_back(&u);
    auto analytic = [](const ShapeUse& u) {
        if (u.inObject || std::abs(u.phimax - 360) > 1e-9 || !(u.radius > 0) || !std::isfinite(u.radius)) return false;
        if (u.type == "sphere") return (!u.zminGiven || u.zmin <= -u.radius) && (!u.zmaxGiven || u.zmax >= u.radius);
        return u.type == "cylinder" && std::isfinite(u.zmin) && std::isfinite(u.zmax) && u.zmin != u.zmax;
    };
    auto similarity = [](const Transform& m) {  // LᵀL = s²·I
        double g[3][3], s2 = 0;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                g[i][j] = 0;
                for (int k = 0; k < 3; ++k) g[i][j] += m.at(k, i) * m.at(k, j);
            }
        s2 = (g[0][0] + g[1][1] + g[2][2]) / 3;
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                if (std::abs(g[i][j] - (i == j ? s2 : 0.0)) > 1e-9 * s2) return false;
        return s2 > 0 && m.at(3, 0) == 0 && m.at(3, 1) == 0 && m.at(3, 2) == 0 && m.at(3, 3) == 1;
    };
    bool one = !uses.empty();
    for (const ShapeUse* u : uses) {
        const ShapeUse& f = *uses[0];
        one = one && analytic(*u) && similarity(u->ctm) && u->type == f.type && u->radius == f.radius &&
              (u->type == "sphere" || (u->zmin == f.zmin && u->zmax == f.zmax)) && u->ctm.m == f.ctm.m;
    }
    if (one) {
        const ShapeUse& u = *uses[0];
        surface = u.type == "sphere" ? json{{"shape", "sphere"}, {"radius", u.radius}}
                                     : json{{"shape", "cylinder"}, {"radius", u.radius}, {"zmin", u.zmin}, {"zmax", u.zmax}};
        objectToWorld_ = u.ctm;
        note = "baked over the " + u.type + " of " + u.loc.str() + " that wears " +
                      (chosen.size() == 1 ? "the material" : "every chosen material") +
                      ": its (u, v), its points in world space, as pbrt shades it";
    }
    return surface;
}

/// Each chosen material's slots (a height slot also as its normal map),
/// pbrt-v4's normal maps, and with the all option the shapes' and unused textures.
void Converter::outputs(const std::vector<const MaterialDecl*>& chosen, PbrtImport& out, json& nodes, json& outs) {
    std::set<std::string> files;
    auto uniqueFile = [&](const std::string& stem, const std::string& ext) {
        std::string f = stem + ext;
        for (int k = 2; files.count(f); ++k) f = stem + "-" + std::to_string(k) + ext;
        files.insert(f);
        return f;
    };
    auto addOutputs = [&](const std::string& stem, size_t tex, bool height, const std::string& material,
                          const std::string& slot) {
        const std::string node = nodeFor(tex, nodes);
        const size_t before = outs.size();
        if (height) {
            outs.push_back({{"node", node}, {"file", uniqueFile(stem, ".exr")}, {"dtype", "float"}});
            const std::string nm = uniqueNode(node + "-normal");
            nodes[nm] = {{"type", "normalmap"}, {"height", node}};
            outs.push_back({{"node", nm}, {"file", uniqueFile(stem, ".normal.png")}});
        } else if (scene_.textures[tex].isFloat) {
            outs.push_back({{"node", node}, {"file", uniqueFile(stem, ".png")}, {"dtype", "uint16"},
                               {"encoding", "linear"}});
        } else {
            outs.push_back({{"node", node}, {"file", uniqueFile(stem, ".png")}});
        }
        for (size_t k = before; k < outs.size(); ++k)
            out.slots.push_back({material, slot, scene_.textures[tex].name, outs[k]["file"].get<std::string>()});
    };
    std::set<size_t> used;
    for (const MaterialDecl* m : chosen) {
        for (auto& [slot, tex] : m->slots) {
            addOutputs(sanitize(m->name, "_-.") + "." + slot, tex, slot == "displacement" || slot == "bumpmap", m->name,
                       slot);
            used.insert(tex);
        }
        // pbrt-v4's normal map (a material parameter, not a texture): the
        // image as pbrt reads it — linear, bilinear at its finest level,
        // repeating — resampled to the bake and written linear.
        if (!m->normalMap.empty() && version_ >= 4) {
            std::error_code ec;
            if (!fs::is_regular_file(m->normalMapPath, ec))
                throw Error(m->normalMapLoc.at(), "material \"" + m->name + "\": normal map \"" + m->normalMap +
                                                      "\" not found (looked for " + m->normalMapPath.string() + ")");
            const std::string nm = uniqueNode(sanitize(m->name, "_-") + "-normalmap");
            nodes[nm] = {{"type", "image"}, {"filename", forGraph(m->normalMapPath).generic_string()},
                         {"filter", "bilinear"}, {"encoding", "linear"}};
            const std::string file = uniqueFile(sanitize(m->name, "_-.") + ".normalmap", ".png");
            outs.push_back({{"node", nm}, {"file", file}, {"encoding", "linear"}});
            out.slots.push_back({m->name, "normalmap", m->normalMap, file});
        }
    }
    // Textures reached through others count as used too.
    for (size_t i = 0; i < scene_.textures.size(); ++i)
        if (!nodeOf_[i].empty()) used.insert(i);
    // Shape textures (alpha cut-outs): not a material's, not unused either;
    // baked with the all option as SHAPE.alpha.png.
    std::set<size_t> onShapes;
    for (const ShapeTexture& st : scene_.shapeTextures) {
        onShapes.insert(st.texture);
        if (used.count(st.texture)) continue;
        out.shapeTextures.push_back(st.shape + "." + st.slot + " (" + scene_.textures[st.texture].name + ")");
        if (opt_.all) addOutputs(sanitize(st.shape, "_-.") + "." + st.slot, st.texture, false, st.shape, st.slot);
    }
    for (size_t i = 0; i < scene_.textures.size(); ++i) {
        if (used.count(i) || onShapes.count(i) || scene_.byName[scene_.textures[i].name] != i) continue;
        out.unreferenced.push_back(scene_.textures[i].name);
        if (opt_.all) addOutputs("texture." + sanitize(scene_.textures[i].name, "_-."), i, false, "", "texture." + scene_.textures[i].name);
    }
}

PbrtImport Converter::convert(const fs::path& scene) {
    PbrtImport out;
    version_ = opt_.version ? opt_.version : (scene_.sawWorldEnd ? 3 : 4);
    out.version = version_;
    checkMaterials();
    const std::vector<const MaterialDecl*> chosen = chooseMaterials();
    std::string surfaceNote;
    const json surface = chooseSurface(chosen, surfaceNote);
    json nodes = json::object(), outs = json::array();
    outputs(chosen, out, nodes, outs);
    if (outs.empty())
        throw Error(scene.string(), std::string(scene_.materials.empty() ? "the scene declares no material"
                                                                   : "no selected material uses a texture") +
                                        ": nothing to bake" + (scene_.textures.empty() ? "" : " (" + option("all") + " bakes every texture)"));
    if (!surfaceNote.empty()) note(surfaceNote);
    if (!projected_.empty() && surface.is_null()) {
        std::string names;
        for (const std::string& n : projected_) names += (names.empty() ? "" : ", ") + n;
        note(std::to_string(projected_.size()) + (projected_.size() == 1 ? " texture maps" : " textures map") +
             " the object's points, not its (u, v): " + names +
             "; baked over the flat square's points (u, v, 0), one slice of each, where pbrt shades them over the "
             "object's geometry, which texbake does not read (it does for one full sphere or cylinder)");
    }
    out.notes = scene_.notes;
    out.graph = {{"version", 1}, {"description", describe(scene)}, {"resolution", {opt_.width, opt_.height}}};
    if (!surface.is_null()) out.graph["surface"] = surface;
    out.graph["nodes"] = nodes;
    out.graph["outputs"] = outs;
    return out;
}

std::string Converter::describe(const fs::path& scene) const {
    std::string description = "Imported from " + scene.filename().string() + " by texbake import-pbrt (pbrt-v" +
                              std::to_string(version_) + " semantics): one output per material texture slot, baked "
                              "over the flat (u, v) square, or the analytic shape a note names.";
    for (auto& n : scene_.notes) description += " Note: " + n + ".";
    return description;
}

}  // namespace texbake::pbrt
