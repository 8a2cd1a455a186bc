#include "pbrt/reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/limits.h"
#include "texbake/error.h"
#include "texbake/registry.h"

namespace texbake::pbrt {

namespace {

/// The choices of texbake node TYPE's parameter PARAM: pbrt's names where
/// they are texbake's (the image node's filter and wrap, the 2D mappings), so
/// the importer accepts what the conversion can bake and no list is kept twice.
const std::vector<std::string>& registryChoices(const char* type, const char* param) {
    for (const ParamSpec& p : builtinRegistry().texture(type)->params)
        if (p.name == param) return p.choices;
    throw std::logic_error(std::string("pbrt reader: the registry has no ") + type + "." + param);
}

std::vector<std::string> planarMappingKinds() {
    std::vector<std::string> kinds;
    for (const NodeType& m : builtinRegistry().mappings())
        if (m.output == "2D") kinds.push_back(m.name);
    return kinds;
}

const std::vector<std::string> kDirectives = {
    "Accelerator",     "ActiveTransform",   "AreaLightSource", "Attribute",        "AttributeBegin",
    "AttributeEnd",    "Camera",            "ColorSpace",      "ConcatTransform",  "CoordinateSystem",
    "CoordSysTransform", "Film",            "Identity",        "Import",           "Include",
    "Integrator",      "LightSource",       "LookAt",          "MakeNamedMaterial", "MakeNamedMedium",
    "Material",        "MediumInterface",   "NamedMaterial",   "ObjectBegin",      "ObjectEnd",
    "ObjectInstance",  "Option",            "PixelFilter",     "Renderer",         "ReverseOrientation",
    "Rotate",          "Sampler",           "Scale",           "Shape",            "SurfaceIntegrator",
    "Texture",         "Transform",         "TransformBegin",  "TransformEnd",     "TransformTimes",
    "Translate",       "VolumeIntegrator",  "WorldBegin",      "WorldEnd"};

}  // namespace

const std::map<std::string, SceneReader::Handler>& SceneReader::directives() {
    static const std::map<std::string, Handler> table = [] {
        std::map<std::string, Handler> t = {
            {"Texture", &SceneReader::texture},
            {"Material", &SceneReader::materialDirective},
            {"NamedMaterial", &SceneReader::namedMaterial},
            {"MakeNamedMaterial", &SceneReader::makeNamedMaterial},
            {"Include", &SceneReader::include},
            {"Import", &SceneReader::include},
            {"Identity", &SceneReader::identityDirective},
            {"Translate", &SceneReader::translateDirective},
            {"Scale", &SceneReader::scaleDirective},
            {"Rotate", &SceneReader::rotateDirective},
            {"LookAt", &SceneReader::lookAt},
            {"Transform", &SceneReader::matrix},
            {"ConcatTransform", &SceneReader::matrix},
            {"CoordinateSystem", &SceneReader::coordinateSystem},
            {"CoordSysTransform", &SceneReader::coordSysTransform},
            {"ActiveTransform", &SceneReader::activeTransform},
            {"AttributeBegin", &SceneReader::begin},
            {"TransformBegin", &SceneReader::begin},
            {"ObjectBegin", &SceneReader::begin},
            {"AttributeEnd", &SceneReader::end},
            {"TransformEnd", &SceneReader::end},
            {"ObjectEnd", &SceneReader::end},
            {"WorldBegin", &SceneReader::worldBegin},
            {"WorldEnd", &SceneReader::worldEnd},
            {"Camera", &SceneReader::camera},
            {"Shape", &SceneReader::shape},
        };
        for (const std::string& name : kDirectives) t.emplace(name, &SceneReader::skip);  // lights, film, ...
        return t;
    }();
    return table;
}

void SceneReader::syntax(const Cursor& c, const std::string& what, const Loc& directive) const {
    if (c.atEnd()) throw Error(directive.str(), "syntax error: the file ends where " + what + " should be");
    throw Error(c.peek().loc.str(), "syntax error: expected " + what + ", got " + describe(c.peek()));
}

std::string SceneReader::str(Cursor& c, const std::string& what, const Loc& d) {
    if (c.atEnd() || c.peek().kind != Token::String) syntax(c, what + " (a quoted string)", d);
    return c.t[c.i++].text;
}

std::vector<double> SceneReader::numbers(Cursor& c, size_t n, const std::string& what, const Loc& d) {
    std::vector<double> v;
    const bool bracket = !c.atEnd() && c.peek().kind == Token::Open;
    if (bracket) ++c.i;
    while (v.size() < n) {
        if (c.atEnd() || c.peek().kind != Token::Number) syntax(c, what + " (" + std::to_string(n) + " numbers)", d);
        v.push_back(c.t[c.i++].number);
    }
    if (bracket) {
        if (c.atEnd() || c.peek().kind != Token::Close) syntax(c, "\"]\" after " + std::to_string(n) + " numbers", d);
        ++c.i;
    }
    return v;
}

void SceneReader::note(const std::string& n) {
    if (noteSeen_.insert(n).second) scene_.notes.push_back(n);
}

std::vector<Param> SceneReader::params(Cursor& c, const Loc& d) {
    std::vector<Param> out;
    while (!c.atEnd() && c.peek().kind == Token::String) {
        const Token& decl = c.t[c.i++];
        Param p;
        p.loc = decl.loc;
        std::istringstream words(decl.text);
        std::string extra;
        if (!(words >> p.type >> p.name) || (words >> extra))
            throw Error(decl.loc.str(), "syntax error: a parameter is declared as \"TYPE NAME\", got \"" + decl.text + "\"");
        if (!paramTypes().count(p.type))
            throw Error(decl.loc.str(), "unknown parameter type \"" + p.type + "\"" +
                                            didYouMean(p.type, paramTypes()));
        auto take = [&](const Token& v) {
            if (v.kind == Token::Number) p.nums.push_back(v.number);
            else if (v.kind == Token::String) p.strs.push_back(v.text);
            else if (isBool(v)) p.bools.push_back(v.text == "true");
            else syntax(c, "a value for \"" + decl.text + "\"", d);
        };
        if (c.atEnd()) syntax(c, "a value for \"" + decl.text + "\"", d);
        if (c.peek().kind == Token::Open) {
            ++c.i;
            while (!c.atEnd() && c.peek().kind != Token::Close) take(c.t[c.i++]);
            if (c.atEnd()) syntax(c, "\"]\" closing the values of \"" + decl.text + "\"", d);
            ++c.i;
        } else {
            take(c.t[c.i++]);
        }
        const int kinds = !p.nums.empty() + !p.strs.empty() + !p.bools.empty();
        if (kinds > 1) throw Error(decl.loc.str(), "\"" + decl.text + "\" mixes numbers, strings and booleans");
        if (p.count() == 0) throw Error(decl.loc.str(), "\"" + decl.text + "\" has no values");
        if (p.type == "bool")
            for (const std::string& s : p.strs) {  // pbrt-v3 writes "bool x" "true"
                if (s != "true" && s != "false")
                    throw Error(decl.loc.str(), "\"" + decl.text + "\" expects true or false, got \"" + s + "\"");
                p.bools.push_back(s == "true");
            }
        if (p.type == "bool") p.strs.clear();
        // Given twice in one directive: pbrt uses the first and says nothing
        // (mmp's villa has such a material); texbake does the same, and says so.
        bool twice = false;
        for (auto& q : out) twice = twice || q.name == p.name;
        if (twice) {
            note(decl.loc.str() + ": parameter \"" + p.name + "\" is given twice; the first is used, as pbrt does");
            continue;
        }
        out.push_back(std::move(p));
    }
    return out;
}

void SceneReader::readFile(const fs::path& file, int depth, const Loc* from) {
    if (depth > 32)
        throw Error(from ? from->at() : file.string(), "Include: more than 32 nested includes (does a file include itself?)");
    std::error_code ec;
    if (fs::is_directory(file, ec)) throw Error(from ? from->at() : file.string(), file.string() + " is a directory, not a pbrt file");
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw Error(from ? from->at() : file.string(),
                    (from ? "cannot open included file " + file.string() + ": " : "cannot open: ") + std::strerror(errno));
    readText(readLimited(in, file.string(), "pbrt scene", maxFileBytes_), file, depth);
}

void SceneReader::readText(const std::string& text, const fs::path& file, int depth) {
    const std::vector<Token> tokens = tokenize(text, file.string());
    const fs::path outerFile = file_;
    const int outerDepth = depth_;
    file_ = file;
    depth_ = depth;
    Cursor c{tokens};
    while (!c.atEnd()) {
        const Token& t = c.t[c.i++];
        if (t.kind != Token::Word || isBool(t))
            throw Error(t.loc.str(), "syntax error: expected a directive (Texture, Material, ...), got " + describe(t));
        auto it = directives().find(t.text);
        if (it == directives().end())
            throw Error(t.loc.str(), "syntax error: unknown directive \"" + t.text + "\"" +
                                         didYouMean(t.text, kDirectives));
        (this->*(it->second))(c, t.loc, t.text);
    }
    file_ = outerFile;
    depth_ = outerDepth;
}

// ---------------------------------------------------------------- directives

void SceneReader::skip(Cursor& c, const Loc&, const std::string&) {
    while (!c.atEnd() && !(c.peek().kind == Token::Word && !isBool(c.peek()))) ++c.i;
}

void SceneReader::materialDirective(Cursor& c, const Loc& d, const std::string&) {
    const std::string type = str(c, "the material's type", d);
    state_.material = "material" + std::to_string(++anonymous_);
    material(state_.material, type, params(c, d), d);
}

void SceneReader::namedMaterial(Cursor& c, const Loc& d, const std::string&) {
    state_.material = str(c, "the material's name", d);
}

void SceneReader::makeNamedMaterial(Cursor& c, const Loc& d, const std::string&) {
    const std::string name = str(c, "the material's name", d);
    std::vector<Param> ps = params(c, d);
    std::string type;
    for (auto& p : ps)
        if (p.name == "type" && p.type == "string" && !p.strs.empty()) type = p.strs[0];
    material(name, type, ps, d);
}

void SceneReader::include(Cursor& c, const Loc& d, const std::string&) {
    const std::string name = str(c, "the file to include", d);
    readFile(resolve(name, file_.parent_path(), sceneDir_), depth_ + 1, &d);
}

void SceneReader::identityDirective(Cursor&, const Loc&, const std::string&) { setTransform(Transform{}); }

void SceneReader::translateDirective(Cursor& c, const Loc& d, const std::string&) {
    auto v = numbers(c, 3, "Translate's x y z", d);
    transformBy(Transform::translate({v[0], v[1], v[2]}));
}

void SceneReader::scaleDirective(Cursor& c, const Loc& d, const std::string&) {
    auto v = numbers(c, 3, "Scale's x y z", d);
    transformBy(Transform::scale({v[0], v[1], v[2]}));
}

void SceneReader::rotateDirective(Cursor& c, const Loc& d, const std::string&) {
    auto v = numbers(c, 4, "Rotate's angle x y z", d);
    if (!(v[1] * v[1] + v[2] * v[2] + v[3] * v[3] > 0)) throw Error(d.at(), "Rotate: the axis must not be the zero vector");
    transformBy(rotate(v[0], v[1], v[2], v[3]));
}

void SceneReader::lookAt(Cursor& c, const Loc& d, const std::string&) {
    auto v = numbers(c, 9, "LookAt's eye, look and up", d);
    const double e[3] = {v[0], v[1], v[2]};
    double f[3] = {v[3] - e[0], v[4] - e[1], v[5] - e[2]}, u[3] = {v[6], v[7], v[8]};
    auto norm = [](double* a) {
        const double l = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        if (!(l > 0)) return false;
        for (int k = 0; k < 3; ++k) a[k] /= l;
        return true;
    };
    double r[3];
    bool ok = norm(f) && norm(u);
    r[0] = u[1] * f[2] - u[2] * f[1];
    r[1] = u[2] * f[0] - u[0] * f[2];
    r[2] = u[0] * f[1] - u[1] * f[0];
    ok = ok && norm(r);
    if (!ok) throw Error(d.at(), "LookAt: eye and look coincide, or up is parallel to the view direction");
    const double nu[3] = {f[1] * r[2] - f[2] * r[1], f[2] * r[0] - f[0] * r[2], f[0] * r[1] - f[1] * r[0]};
    Transform worldFromCamera = Transform{};
    for (int k = 0; k < 3; ++k) {
        worldFromCamera.at(k, 0) = r[k];
        worldFromCamera.at(k, 1) = nu[k];
        worldFromCamera.at(k, 2) = f[k];
        worldFromCamera.at(k, 3) = e[k];
    }
    Transform cameraFromWorld;
    worldFromCamera.inverse(cameraFromWorld);  // orthonormal with a translation: never singular
    transformBy(cameraFromWorld);
}

void SceneReader::matrix(Cursor& c, const Loc& d, const std::string& name) {
    auto v = numbers(c, 16, name + "'s 16 matrix entries", d);
    Transform m;
    for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k) m.at(r, k) = v[size_t(k * 4 + r)];  // pbrt lists the matrix by columns
    if (name == "Transform") setTransform(m);
    else transformBy(m);
}

void SceneReader::coordinateSystem(Cursor& c, const Loc& d, const std::string&) {
    named_[str(c, "the coordinate system's name", d)] = state_.ctm;
}

void SceneReader::coordSysTransform(Cursor& c, const Loc& d, const std::string&) {
    const std::string name = str(c, "the coordinate system's name", d);
    auto it = named_.find(name);
    if (it == named_.end()) {
        std::vector<std::string> names;
        for (auto& kv : named_) names.push_back(kv.first);
        throw Error(d.at(), "CoordSysTransform: no coordinate system named \"" + name + "\"" +
                                didYouMean(name, names));
    }
    setTransform(it->second);
}

void SceneReader::activeTransform(Cursor& c, const Loc& d, const std::string&) {
    if (c.atEnd() || c.peek().kind != Token::Word) syntax(c, "StartTime, EndTime or All", d);
    const std::string w = c.t[c.i++].text;
    if (w != "StartTime" && w != "EndTime" && w != "All")
        throw Error(c.t[c.i - 1].loc.str(), "ActiveTransform takes StartTime, EndTime or All, got \"" + w + "\"");
    endTimeOnly_ = w == "EndTime";  // texbake bakes at the start time
}

void SceneReader::begin(Cursor& c, const Loc& d, const std::string& name) {
    stack_.push_back(state_);
    objectDepth_ += name == "ObjectBegin";
    skip(c, d, name);
}

void SceneReader::end(Cursor&, const Loc& d, const std::string& name) {
    if (stack_.empty()) throw Error(d.at(), name + " without a matching begin");
    state_ = stack_.back();
    stack_.pop_back();
    objectDepth_ -= name == "ObjectEnd" && objectDepth_ > 0;
}

void SceneReader::worldBegin(Cursor&, const Loc&, const std::string&) {
    state_.ctm = Transform{};
    named_["world"] = state_.ctm;
}

void SceneReader::worldEnd(Cursor&, const Loc&, const std::string&) { scene_.sawWorldEnd = true; }

void SceneReader::camera(Cursor& c, const Loc& d, const std::string& name) {
    Transform inv;
    if (state_.ctm.inverse(inv)) named_["camera"] = inv;
    skip(c, d, name);
}

/// A Shape: only its "texture alpha" / "texture shadowalpha" are read, and
/// what the surface choice needs of a sphere or cylinder (the rest skipped,
/// unchecked: meshes are pbrt's business).
void SceneReader::shape(Cursor& c, const Loc& d, const std::string&) {
        const std::string type = !c.atEnd() && c.peek().kind == Token::String ? c.t[c.i++].text : "shape";
        const std::string label = sanitize(type, "_-") + std::to_string(++shapes_);
        ShapeUse use;
        use.type = type, use.material = state_.material, use.ctm = state_.ctm, use.loc = d, use.inObject = objectDepth_ > 0;
        while (!c.atEnd() && !(c.peek().kind == Token::Word && !isBool(c.peek()))) {
            const Token& decl = c.t[c.i++];
            if (decl.kind != Token::String) continue;
            std::istringstream words(decl.text);
            std::string ptype, pname, extra;
            if (!(words >> ptype >> pname) || (words >> extra)) continue;
            if (ptype == "float" && (pname == "radius" || pname == "zmin" || pname == "zmax" || pname == "phimax")) {
                const bool bracket = !c.atEnd() && c.peek().kind == Token::Open;
                if (bracket) ++c.i;
                if (!c.atEnd() && c.peek().kind == Token::Number) {
                    const double v = c.t[c.i++].number;
                    if (pname == "radius") use.radius = v;
                    else if (pname == "zmin") use.zmin = v, use.zminGiven = true;
                    else if (pname == "zmax") use.zmax = v, use.zmaxGiven = true;
                    else use.phimax = v;
                }
                if (bracket && !c.atEnd() && c.peek().kind == Token::Close) ++c.i;
                continue;
            }
            if (ptype != "texture" || (pname != "alpha" && pname != "shadowalpha")) continue;
            Param p;
            p.type = ptype, p.name = pname, p.loc = decl.loc;
            const bool bracket = !c.atEnd() && c.peek().kind == Token::Open;
            if (bracket) ++c.i;
            while (!c.atEnd() && c.peek().kind == Token::String && (bracket || p.strs.empty())) p.strs.push_back(c.t[c.i++].text);
            if (bracket && !c.atEnd() && c.peek().kind == Token::Close) ++c.i;
            scene_.shapeTextures.push_back({label, pname, lookupTexture(p, "Shape \"" + type + "\"")});
        }
        scene_.shapeUses.push_back(std::move(use));
    }

// ---------------------------------------------------------------- textures and materials

size_t SceneReader::lookupTexture(const Param& p, const std::string& directive) {
    if (p.strs.size() != 1)
        throw Error(p.loc.at(), directive + ": \"texture " + p.name + "\" names one texture, got " +
                                    std::to_string(p.count()) + " values");
    auto it = scene_.byName.find(p.strs[0]);
    if (it == scene_.byName.end()) {
        std::vector<std::string> names;
        for (auto& kv : scene_.byName) names.push_back(kv.first);
        throw Error(p.loc.at(), directive + ": texture \"" + p.strs[0] + "\" is not declared before its use" +
                                    didYouMean(p.strs[0], names));
    }
    return it->second;
}

void SceneReader::texture(Cursor& c, const Loc& d, const std::string&) {
    TextureDecl t;
    t.loc = d;
    t.name = str(c, "the texture's name", d);
    const std::string type = str(c, "the texture's type (\"float\" or \"spectrum\")", d);
    if (type != "float" && type != "spectrum" && type != "color" && type != "rgb")
        throw Error(d.at(), "Texture \"" + t.name + "\": type \"" + type +
                                "\" is neither \"float\" nor \"spectrum\" (pbrt-v3: \"color\")");
    t.isFloat = type == "float";
    t.cls = str(c, "the texture's class", d);
    t.params = params(c, d);
    t.ctm = state_.ctm;
    checkTextureParams(t);
    scene_.byName[t.name] = scene_.textures.size();  // a later declaration of the name replaces it, as in pbrt-v3
    scene_.textures.push_back(std::move(t));
}

void SceneReader::checkTextureParams(TextureDecl& t) {
    const std::string where = "Texture \"" + t.name + "\"";
    auto cls = classes().find(t.cls);
    if (cls == classes().end()) {
        std::vector<std::string> names;
        for (auto& kv : classes()) names.push_back(kv.first);
        throw Error(t.loc.at(), where + ": unknown texture class \"" + t.cls + "\"" +
                                    didYouMean(t.cls, names));
    }
    if (t.cls == "ptex")
        throw Error(t.loc.at(), where + ": ptex is not supported: its texels live on the mesh's faces, and texbake "
                                        "bakes synthetic surfaces that have none");
    const ClassSpec& spec = cls->second;
    if (spec.only == 1 && !t.isFloat) throw Error(t.loc.at(), where + ": pbrt's " + t.cls + " is a float texture only");
    if (spec.only == 2 && t.isFloat)
        throw Error(t.loc.at(), where + ": pbrt's " + t.cls + " is a spectrum texture only");
    std::vector<std::pair<std::string, PK>> all = spec.params;
    if (spec.mapping2D) all.insert(all.end(), mapping2DParams().begin(), mapping2DParams().end());
    for (Param& p : t.params) checkParam(t, all, p);
    checkValues(t);
    if (t.cls == "imagemap") checkImagemap(t);
}

/// One parameter of `t` against its class's list `all`: known, of a type and
/// count the class takes; a texture reference looked up, of the right kind.
void SceneReader::checkParam(const TextureDecl& t, const std::vector<std::pair<std::string, PK>>& all, Param& p) {
    const std::string where = "Texture \"" + t.name + "\"";
    const std::string full = "\"" + p.type + " " + p.name + "\"";
    auto it = std::find_if(all.begin(), all.end(), [&](auto& kv) { return kv.first == p.name; });
    if (it == all.end()) {
        std::vector<std::string> names;
        for (auto& kv : all) names.push_back(kv.first);
        throw Error(p.loc.at(), where + ": " + t.cls + " has no parameter \"" + p.name + "\"" +
                                    didYouMean(p.name, names));
    }
    auto wrong = [&](const std::string& expected) {
        throw Error(p.loc.at(), where + ": " + full + " has the wrong type or count: expected " + expected);
    };
    const PK kind = it->second;
    const bool floatValued = kind == PK::FloatTex || (kind == PK::T && t.isFloat);
    if (p.type == "texture" && (kind == PK::T || kind == PK::FloatTex)) {
        p.ref = lookupTexture(p, where);
        const TextureDecl& r = scene_.textures[p.ref];
        if (r.isFloat != floatValued)
            throw Error(p.loc.at(), where + ": \"" + p.name + "\" needs a " + (floatValued ? "float" : "spectrum") +
                                        " texture, and \"" + r.name + "\" is a " +
                                        (r.isFloat ? "float" : "spectrum") + " texture");
        return;
    }
    if ((p.type == "spectrum" || p.type == "blackbody") && kind == PK::T && !t.isFloat)
        throw Error(p.loc.at(), where + ": " + full + ": only RGB spectra are supported (texbake bakes RGB); "
                                        "give \"rgb " + p.name + "\" [r g b]");
    switch (kind) {
        case PK::T:
        case PK::FloatTex:
            if (floatValued && !(p.type == "float" && p.nums.size() == 1))
                wrong("\"float " + p.name + "\" [x] or \"texture " + p.name + "\" \"NAME\"");
            if (!floatValued && !((p.type == "rgb" || p.type == "color") && p.nums.size() == 3))
                wrong("\"rgb " + p.name + "\" [r g b] or \"texture " + p.name + "\" \"NAME\"");
            break;
        case PK::Float:
            if (p.type != "float" || p.nums.size() != 1) wrong("\"float " + p.name + "\" [x]");
            break;
        case PK::Int:
            if (p.type != "integer" || p.nums.size() != 1 || p.nums[0] != std::floor(p.nums[0]) ||
                std::fabs(p.nums[0]) > 1e6)
                wrong("\"integer " + p.name + "\" [n]");
            break;
        case PK::Bool:
            if (p.type != "bool" || p.bools.size() != 1) wrong("\"bool " + p.name + "\" [true|false]");
            break;
        case PK::String:
            if (p.type != "string" || p.strs.size() != 1) wrong("\"string " + p.name + "\" [\"...\"]");
            break;
        case PK::Vector:
            if ((p.type != "vector" && p.type != "vector3" && p.type != "point" && p.type != "point3" &&
                 p.type != "normal" && p.type != "normal3") ||
                p.nums.size() != 3)
                wrong("\"vector3 " + p.name + "\" [x y z]");
            break;
    }
}

/// The checks whose answer does not depend on the rest of the file.
void SceneReader::checkValues(const TextureDecl& t) const {
    const std::string where = "Texture \"" + t.name + "\"";
    if (const Param* p = find(t, "dimension"); p && p->nums[0] != 2 && p->nums[0] != 3)
        throw Error(p->loc.at(), where + ": dimension must be 2 or 3, got " + std::to_string(int(p->nums[0])));
    if (const Param* p = find(t, "aamode"); p && p->strs[0] != "closedform" && p->strs[0] != "none")
        throw Error(p->loc.at(), where + ": aamode must be \"closedform\" or \"none\", got \"" + p->strs[0] + "\"");
    if (const Param* p = find(t, "mapping")) {
        static const std::vector<std::string> kinds = planarMappingKinds();
        if (std::find(kinds.begin(), kinds.end(), p->strs[0]) == kinds.end())
            throw Error(p->loc.at(), where + ": unknown mapping \"" + p->strs[0] + "\"" +
                                         didYouMean(p->strs[0], kinds));
    }
    if (const Param* p = find(t, "octaves"); p && (p->nums[0] < 1 || p->nums[0] > 30))
        throw Error(p->loc.at(), where + ": octaves must be in [1, 30]");
    if (const Param* p = find(t, "dir"); p && !(p->nums[0] * p->nums[0] + p->nums[1] * p->nums[1] + p->nums[2] * p->nums[2] > 0))
        throw Error(p->loc.at(), where + ": dir must not be the zero vector");
}

/// An imagemap's file (found where pbrt looks) and its choices.
void SceneReader::checkImagemap(const TextureDecl& t) const {
    const std::string where = "Texture \"" + t.name + "\"";
    const Param* f = find(t, "filename");
    if (!f) throw Error(t.loc.at(), where + ": imagemap needs \"string filename\"");
    const fs::path img = resolve(f->strs[0], sceneDir_, fs::path(t.loc.file).parent_path());
    std::error_code ec;
    if (!fs::is_regular_file(img, ec))
        throw Error(f->loc.at(), where + ": image \"" + f->strs[0] + "\" not found (looked for " + img.string() + ")");
    if (const Param* p = find(t, "filter")) {
        const std::vector<std::string>& names = registryChoices("image", "filter");  // and pbrt's "EWA"
        if (p->strs[0] != "EWA" && std::find(names.begin(), names.end(), p->strs[0]) == names.end())
            throw Error(p->loc.at(), where + ": unknown filter \"" + p->strs[0] + "\"" +
                                         didYouMean(p->strs[0], names));
    }
    if (const Param* p = find(t, "wrap")) {
        const std::vector<std::string>& names = registryChoices("image", "wrap");
        if (p->strs[0] == "octahedralsphere")
            throw Error(p->loc.at(), where + ": wrap \"octahedralsphere\" is not supported (texbake's image "
                                             "node wraps repeat, black or clamp)");
        if (std::find(names.begin(), names.end(), p->strs[0]) == names.end())
            throw Error(p->loc.at(), where + ": unknown wrap \"" + p->strs[0] + "\"" +
                                         didYouMean(p->strs[0], names));
    }
    if (const Param* p = find(t, "encoding")) {
        const std::string& e = p->strs[0];
        bool ok = e == "sRGB" || e == "linear";
        if (e.rfind("gamma ", 0) == 0) {
            char* end = nullptr;
            const double g = std::strtod(e.c_str() + 6, &end);
            ok = *end == 0 && g > 0 && std::isfinite(g);
        }
        if (!ok) throw Error(p->loc.at(), where + ": encoding must be \"sRGB\", \"linear\" or \"gamma G\", got \"" + e + "\"");
    }
    if (const Param* p = find(t, "maxanisotropy"); p && !(p->nums[0] >= 1))
        throw Error(p->loc.at(), where + ": maxanisotropy must be at least 1");
}

void SceneReader::material(const std::string& name, const std::string& type, const std::vector<Param>& ps,
                           const Loc& d) {
    MaterialDecl m;
    m.name = name;
    m.type = type;
    m.loc = d;
    m.typeLoc = d;
    for (const Param& p : ps)
        if (p.name == "type" && p.type == "string") m.typeLoc = p.loc;
    const std::string where = "material \"" + name + "\"";
    for (const Param& p : ps) {
        if (p.type == "string" && p.name == "normalmap" && !p.strs.empty()) {
            m.normalMap = p.strs[0];
            m.normalMapPath = resolve(p.strs[0], sceneDir_, fs::path(p.loc.file).parent_path());
            m.normalMapLoc = p.loc;
            continue;
        }
        if (p.type != "texture") continue;  // constants are not textures: nothing to bake
        const size_t ref = lookupTexture(p, where);
        const bool height = p.name == "displacement" || p.name == "bumpmap";
        if (height && !scene_.textures[ref].isFloat)
            throw Error(p.loc.at(), where + ": \"" + p.name + "\" needs a float texture, and \"" + scene_.textures[ref].name +
                                        "\" is a spectrum texture");
        m.slots.push_back({p.name, ref});
        m.slotLocs.push_back(p.loc);
    }
    for (auto& other : scene_.materials)
        if (other.name == name) {
            other = std::move(m);  // redefined: the later one is the one pbrt uses
            return;
        }
    scene_.materials.push_back(std::move(m));
}

}  // namespace texbake::pbrt
