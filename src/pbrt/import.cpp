// pbrt-v3/v4 scene files to texbake graphs. Reads the token stream of the
// scene format (quoted strings, numbers, [ ] arrays, bare directive names,
// # comments), follows Include/Import, tracks the current transform, keeps
// the Texture and material directives and skips everything else. Textures
// are converted only when a selected material reaches them.

#include "texbake/pbrt.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "texbake/error.h"
#include "core/limits.h"

namespace texbake {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

struct Loc {
    std::string file;
    int line = 0, col = 0;
    std::string str() const { return file + ":" + std::to_string(line) + ":" + std::to_string(col); }
    /// file:line, for errors that concern a whole directive.
    std::string at() const { return file + ":" + std::to_string(line); }
};

struct Token {
    enum Kind { String, Number, Word, Open, Close } kind;
    std::string text;
    double number = 0;
    Loc loc;
};

std::string describe(const Token& t) {
    switch (t.kind) {
        case Token::String: return "the string \"" + t.text + "\"";
        case Token::Number: return "the number " + t.text;
        case Token::Word: return "\"" + t.text + "\"";
        case Token::Open: return "\"[\"";
        case Token::Close: return "\"]\"";
    }
    return "?";
}

/// True if `s` is well-formed UTF-8 (names and file names go into JSON).
bool validUtf8(const std::string& s) {
    for (size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        size_t n = c < 0x80 ? 0 : (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : 9;
        if (n == 9 || i + n >= s.size()) return false;
        if (n == 1 && c < 0xC2) return false;  // overlong
        uint32_t cp = n == 0 ? c : n == 1 ? c & 0x1F : n == 2 ? c & 0x0F : c & 0x07;
        for (size_t k = 1; k <= n; ++k) {
            const unsigned char d = static_cast<unsigned char>(s[i + k]);
            if ((d >> 6) != 0x2) return false;
            cp = (cp << 6) | (d & 0x3F);
        }
        if ((n == 2 && (cp < 0x800 || (cp >= 0xD800 && cp <= 0xDFFF))) || (n == 3 && (cp < 0x10000 || cp > 0x10FFFF)))
            return false;
        i += n + 1;
    }
    return true;
}

std::vector<Token> tokenize(const std::string& text, const std::string& file) {
    std::vector<Token> out;
    int line = 1, col = 1;
    size_t i = 0;
    auto advance = [&](size_t k) {
        for (size_t j = 0; j < k && i < text.size(); ++j, ++i) {
            if (text[i] == '\n') {
                ++line;
                col = 1;
            } else {
                ++col;
            }
        }
    };
    while (i < text.size()) {
        const char c = text[i];
        if (std::isspace(static_cast<unsigned char>(c))) {
            advance(1);
            continue;
        }
        if (c == '#') {
            while (i < text.size() && text[i] != '\n') advance(1);
            continue;
        }
        Token t{Token::Word, "", 0, {file, line, col}};
        if (c == '[' || c == ']') {
            t.kind = c == '[' ? Token::Open : Token::Close;
            t.text = std::string(1, c);
            advance(1);
        } else if (c == '"') {
            t.kind = Token::String;
            advance(1);
            for (;;) {
                if (i >= text.size() || text[i] == '\n')
                    throw Error(t.loc.str(), "syntax error: string not closed on its line (a \" is missing)");
                char d = text[i];
                if (d == '"') {
                    advance(1);
                    break;
                }
                if (d == '\\' && i + 1 < text.size()) {
                    const char e = text[i + 1];
                    d = e == 'n' ? '\n' : e == 't' ? '\t' : e;
                    advance(1);
                }
                t.text.push_back(d);
                advance(1);
            }
            if (!validUtf8(t.text)) throw Error(t.loc.str(), "syntax error: the string is not valid UTF-8");
        } else {
            const size_t start = i;
            while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) && text[i] != '[' &&
                   text[i] != ']' && text[i] != '"' && text[i] != '#')
                advance(1);
            t.text = text.substr(start, i - start);
            const char first = t.text[0];
            if (std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+' || first == '.') {
                char* end = nullptr;
                t.number = std::strtod(t.text.c_str(), &end);
                if (end != t.text.c_str() + t.text.size() || !std::isfinite(t.number))
                    throw Error(t.loc.str(), "syntax error: \"" + t.text + "\" is not a finite number");
                t.kind = Token::Number;
            } else {
                for (char d : t.text)
                    if (!(std::isalnum(static_cast<unsigned char>(d)) || d == '_'))
                        throw Error(t.loc.str(), "syntax error: unexpected \"" + t.text + "\"");
            }
        }
        out.push_back(std::move(t));
    }
    return out;
}

// ---------------------------------------------------------------- transforms

using Mat4 = std::array<std::array<double, 4>, 4>;

Mat4 identity() {
    Mat4 m{};
    for (int i = 0; i < 4; ++i) m[i][i] = 1;
    return m;
}

Mat4 mul(const Mat4& a, const Mat4& b) {
    Mat4 m{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) m[i][j] += a[i][k] * b[k][j];
    return m;
}

bool isIdentity(const Mat4& m) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (m[i][j] != (i == j ? 1.0 : 0.0)) return false;
    return true;
}

/// Gauss-Jordan with partial pivoting; false if singular.
bool invert(const Mat4& a, Mat4& inv) {
    Mat4 m = a;
    inv = identity();
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::fabs(m[r][c]) > std::fabs(m[piv][c])) piv = r;
        if (!(std::fabs(m[piv][c]) > 1e-300)) return false;
        std::swap(m[c], m[piv]);
        std::swap(inv[c], inv[piv]);
        const double d = m[c][c];
        for (int j = 0; j < 4; ++j) {
            m[c][j] /= d;
            inv[c][j] /= d;
        }
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            const double f = m[r][c];
            for (int j = 0; j < 4; ++j) {
                m[r][j] -= f * m[c][j];
                inv[r][j] -= f * inv[c][j];
            }
        }
    }
    for (auto& row : inv)
        for (double& x : row)
            if (!std::isfinite(x)) return false;
    return true;
}

Mat4 translate(double x, double y, double z) {
    Mat4 m = identity();
    m[0][3] = x;
    m[1][3] = y;
    m[2][3] = z;
    return m;
}

Mat4 scale(double x, double y, double z) {
    Mat4 m = identity();
    m[0][0] = x;
    m[1][1] = y;
    m[2][2] = z;
    return m;
}

/// Right-handed rotation by `degrees` about the unit axis (Rodrigues).
Mat4 rotate(double degrees, double x, double y, double z) {
    const double len = std::sqrt(x * x + y * y + z * z);
    x /= len;
    y /= len;
    z /= len;
    const double th = degrees * M_PI / 180, s = std::sin(th), c = std::cos(th), k = 1 - c;
    Mat4 m = identity();
    m[0] = {x * x + (1 - x * x) * c, x * y * k - z * s, x * z * k + y * s, 0};
    m[1] = {x * y * k + z * s, y * y + (1 - y * y) * c, y * z * k - x * s, 0};
    m[2] = {x * z * k - y * s, y * z * k + x * s, z * z + (1 - z * z) * c, 0};
    return m;
}

// ---------------------------------------------------------------- parameters

struct Param {
    std::string type, name;
    Loc loc;
    std::vector<double> nums;
    std::vector<std::string> strs;
    std::vector<bool> bools;
    size_t ref = 0;  ///< for "texture": the declaration it names
    size_t count() const { return nums.size() + strs.size() + bools.size(); }
};

const std::set<std::string> kParamTypes = {"float",  "integer", "bool",   "string",  "texture", "rgb",
                                           "color",  "spectrum", "blackbody", "point", "point2", "point3",
                                           "vector", "vector2", "vector3", "normal", "normal3"};

/// How a texture class's parameter may be given.
enum class PK { T, FloatTex, Float, Int, Bool, String, Vector };

struct ClassSpec {
    std::vector<std::pair<std::string, PK>> params;
    bool mapping2D = false;  ///< takes pbrt's 2D mapping parameters
    int only = 0;            ///< 1: float textures only, 2: spectrum only
};

const std::map<std::string, ClassSpec>& classes() {
    static const std::map<std::string, ClassSpec> c = {
        {"constant", {{{"value", PK::T}}}},
        {"scale", {{{"tex1", PK::T}, {"tex2", PK::T}, {"tex", PK::T}, {"scale", PK::FloatTex}}}},
        {"mix", {{{"tex1", PK::T}, {"tex2", PK::T}, {"amount", PK::FloatTex}}}},
        {"directionmix", {{{"tex1", PK::T}, {"tex2", PK::T}, {"dir", PK::Vector}}}},
        {"bilerp", {{{"v00", PK::T}, {"v01", PK::T}, {"v10", PK::T}, {"v11", PK::T}}, true}},
        {"checkerboard",
         {{{"tex1", PK::T}, {"tex2", PK::T}, {"dimension", PK::Int}, {"aamode", PK::String}}, true}},
        {"dots", {{{"inside", PK::T}, {"outside", PK::T}}, true}},
        {"fbm", {{{"octaves", PK::Int}, {"roughness", PK::Float}}}},
        {"wrinkled", {{{"octaves", PK::Int}, {"roughness", PK::Float}}}},
        {"windy", {{}}},
        {"marble",
         {{{"octaves", PK::Int}, {"roughness", PK::Float}, {"scale", PK::Float}, {"variation", PK::Float}},
          false,
          2}},
        {"imagemap",
         {{{"filename", PK::String},
           {"filter", PK::String},
           {"maxanisotropy", PK::Float},
           {"wrap", PK::String},
           {"scale", PK::Float},
           {"invert", PK::Bool},
           {"encoding", PK::String},
           {"gamma", PK::Bool},
           {"trilinear", PK::Bool}},
          true}},
        {"uv", {{}, true, 2}},
        {"ptex", {{}}},
    };
    return c;
}

const std::vector<std::pair<std::string, PK>> kMapping2D = {{"mapping", PK::String}, {"uscale", PK::Float},
                                                            {"vscale", PK::Float},   {"udelta", PK::Float},
                                                            {"vdelta", PK::Float},   {"v1", PK::Vector},
                                                            {"v2", PK::Vector}};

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

struct TextureDecl {
    std::string name, cls;
    bool isFloat = false;
    std::vector<Param> params;
    Mat4 ctm;
    Loc loc;
    std::string node;  ///< its node name once converted
};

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

std::string sanitize(const std::string& s, const char* keep) {
    std::string o;
    for (char c : s)
        o.push_back(std::isalnum(static_cast<unsigned char>(c)) || std::strchr(keep, c) ? c : '_');
    return o.empty() ? "_" : o;
}

class SceneReader {
  public:
    SceneReader(const PbrtImportOptions& o, const fs::path& scene) : opt_(o), sceneDir_(scene.parent_path()) {}

    void readFile(const fs::path& file, int depth, const Loc* from);
    /// `file` names the text in messages; its folder resolves Include.
    void readText(const std::string& text, const fs::path& file, int depth);
    PbrtImport finish(const fs::path& scene);

  private:
    struct Cursor {
        const std::vector<Token>& t;
        size_t i = 0;
        bool atEnd() const { return i >= t.size(); }
        const Token& peek() const { return t[i]; }
    };

    [[noreturn]] void syntax(const Cursor& c, const std::string& what, const Loc& directive) const {
        if (c.atEnd()) throw Error(directive.str(), "syntax error: the file ends where " + what + " should be");
        throw Error(c.peek().loc.str(), "syntax error: expected " + what + ", got " + describe(c.peek()));
    }
    std::string str(Cursor& c, const std::string& what, const Loc& d) {
        if (c.atEnd() || c.peek().kind != Token::String) syntax(c, what + " (a quoted string)", d);
        return c.t[c.i++].text;
    }
    std::vector<double> numbers(Cursor& c, size_t n, const std::string& what, const Loc& d) {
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
    static bool isBool(const Token& t) { return t.kind == Token::Word && (t.text == "true" || t.text == "false"); }
    std::vector<Param> params(Cursor& c, const Loc& d);
    void skipDirective(Cursor& c) {
        while (!c.atEnd() && !(c.peek().kind == Token::Word && !isBool(c.peek()))) ++c.i;
    }
    void transformBy(const Mat4& m) {
        if (!endTimeOnly_) ctm_ = mul(ctm_, m);
    }
    void setTransform(const Mat4& m) {
        if (!endTimeOnly_) ctm_ = m;
    }

    void texture(Cursor& c, const Loc& d);
    /// A Shape: only its "texture alpha" / "texture shadowalpha" are read
    /// (the rest skipped as before, unchecked: meshes are pbrt's business).
    void shape(Cursor& c, const Loc& d) {
        const std::string type = !c.atEnd() && c.peek().kind == Token::String ? c.t[c.i++].text : "shape";
        const std::string label = sanitize(type, "_-") + std::to_string(++shapes_);
        ShapeUse use;
        use.type = type, use.material = currentMaterial_, use.ctm = ctm_, use.loc = d, use.inObject = objectDepth_ > 0;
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
            shapeTextures_.push_back({label, pname, lookupTexture(p, "Shape \"" + type + "\"")});
        }
        shapeUses_.push_back(std::move(use));
    }
    void material(const std::string& name, const std::string& type, const std::vector<Param>& ps, const Loc& d);
    /// Every material's type and texture parameters against pbrt's lists.
    void checkMaterials() const;
    void checkTextureParams(TextureDecl& t);
    size_t lookupTexture(const Param& p, const std::string& directive);

    // conversion
    std::string nodeFor(size_t index, json& nodes);
    json value(const TextureDecl& t, const std::string& name, PK kind, const json& def, json& nodes);
    json mapping2D(const TextureDecl& t);
    json mapping3D(const TextureDecl& t);
    const Param* find(const TextureDecl& t, const std::string& name) const {
        for (auto& p : t.params)
            if (p.name == name) return &p;
        return nullptr;
    }
    std::string uniqueNode(const std::string& base) {
        std::string n = sanitize(base, "_-");
        for (int k = 2; usedNodes_.count(n); ++k) n = sanitize(base, "_-") + "-" + std::to_string(k);
        usedNodes_.insert(n);
        return n;
    }
    /// An image's path as the graph names it: relative to the folder the
    /// graph is read from (the scene's, unless told another), else absolute.
    fs::path forGraph(const fs::path& img) const {
        const fs::path base = opt_.graphDir.empty() ? sceneDir_ : opt_.graphDir;
        std::error_code ec;
        fs::path rel = fs::relative(fs::absolute(img, ec), fs::absolute(base.empty() ? "." : base, ec), ec);
        if (ec || rel.empty()) rel = fs::absolute(img, ec);
        return rel;
    }

    fs::path resolve(const std::string& name, const fs::path& first, const fs::path& second) const {
        fs::path p(name);
        if (p.is_absolute()) return p;
        std::error_code ec;
        if (fs::exists(first / p, ec) || second.empty()) return first / p;
        return second / p;
    }

    const PbrtImportOptions& opt_;
    fs::path sceneDir_;
    Mat4 ctm_ = identity();
    std::vector<Mat4> stack_;
    std::map<std::string, Mat4> named_;
    bool endTimeOnly_ = false, sawWorldEnd_ = false;
    int version_ = 4;
    std::vector<TextureDecl> textures_;
    std::map<std::string, size_t> byName_;
    std::vector<MaterialDecl> materials_;
    struct ShapeTexture {
        std::string shape, slot;  ///< "sphere3", "alpha"
        size_t texture;
    };
    std::vector<ShapeTexture> shapeTextures_;
    int shapes_ = 0;
    int anonymous_ = 0, nesting_ = 0;
    /// The graphics state's material (NamedMaterial, or a Material
    /// directive's own), saved and restored with the transform.
    std::string currentMaterial_;
    std::vector<std::string> materialStack_;
    int objectDepth_ = 0;  ///< inside ObjectBegin: shapes placed by instances, their transform unknown here
    /// A Shape as far as the surface choice needs it.
    struct ShapeUse {
        std::string type, material;
        double radius = 1, zmin = -1, zmax = 1, phimax = 360;
        bool zminGiven = false, zmaxGiven = false, inObject = false;
        Mat4 ctm;
        Loc loc;
    };
    std::vector<ShapeUse> shapeUses_;
    Mat4 objectToWorld_ = identity();  ///< the analytic shape's, when the graph bakes over it
    std::set<std::string> usedNodes_;
    std::vector<std::string> notes_;
    std::set<std::string> noteSeen_;
    std::vector<std::string> projected_;  ///< textures whose map depends on the object's points, as "NAME (KIND)"
    void note(const std::string& n) {
        if (noteSeen_.insert(n).second) notes_.push_back(n);
    }
};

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
        if (!kParamTypes.count(p.type))
            throw Error(decl.loc.str(), "unknown parameter type \"" + p.type + "\"" +
                                            didYouMean(closestMatch(p.type, kParamTypes)));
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
    readText(readLimited(in, file.string(), "pbrt scene"), file, depth);
}

void SceneReader::readText(const std::string& text, const fs::path& file, int depth) {
    const std::vector<Token> tokens = tokenize(text, file.string());
    Cursor c{tokens};
    while (!c.atEnd()) {
        const Token& t = c.t[c.i++];
        if (t.kind != Token::Word || isBool(t))
            throw Error(t.loc.str(), "syntax error: expected a directive (Texture, Material, ...), got " + describe(t));
        const std::string& dname = t.text;
        const Loc& d = t.loc;
        if (dname == "Texture") {
            texture(c, d);
        } else if (dname == "Material") {
            const std::string type = str(c, "the material's type", d);
            currentMaterial_ = "material" + std::to_string(++anonymous_);
            material(currentMaterial_, type, params(c, d), d);
        } else if (dname == "NamedMaterial") {
            currentMaterial_ = str(c, "the material's name", d);
        } else if (dname == "MakeNamedMaterial") {
            const std::string name = str(c, "the material's name", d);
            std::vector<Param> ps = params(c, d);
            std::string type;
            for (auto& p : ps)
                if (p.name == "type" && p.type == "string" && !p.strs.empty()) type = p.strs[0];
            material(name, type, ps, d);
        } else if (dname == "Include" || dname == "Import") {
            const std::string name = str(c, "the file to include", d);
            readFile(resolve(name, file.parent_path(), sceneDir_), depth + 1, &d);
        } else if (dname == "Identity") {
            setTransform(identity());
        } else if (dname == "Translate") {
            auto v = numbers(c, 3, "Translate's x y z", d);
            transformBy(translate(v[0], v[1], v[2]));
        } else if (dname == "Scale") {
            auto v = numbers(c, 3, "Scale's x y z", d);
            transformBy(scale(v[0], v[1], v[2]));
        } else if (dname == "Rotate") {
            auto v = numbers(c, 4, "Rotate's angle x y z", d);
            if (!(v[1] * v[1] + v[2] * v[2] + v[3] * v[3] > 0))
                throw Error(d.at(), "Rotate: the axis must not be the zero vector");
            transformBy(rotate(v[0], v[1], v[2], v[3]));
        } else if (dname == "LookAt") {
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
            Mat4 worldFromCamera = identity();
            for (int k = 0; k < 3; ++k) {
                worldFromCamera[k][0] = r[k];
                worldFromCamera[k][1] = nu[k];
                worldFromCamera[k][2] = f[k];
                worldFromCamera[k][3] = e[k];
            }
            Mat4 cameraFromWorld;
            invert(worldFromCamera, cameraFromWorld);  // orthonormal with a translation: never singular
            transformBy(cameraFromWorld);
        } else if (dname == "Transform" || dname == "ConcatTransform") {
            auto v = numbers(c, 16, dname + "'s 16 matrix entries", d);
            Mat4 m;
            for (int r = 0; r < 4; ++r)
                for (int k = 0; k < 4; ++k) m[r][k] = v[size_t(k * 4 + r)];  // pbrt lists the matrix by columns
            if (dname == "Transform") setTransform(m);
            else transformBy(m);
        } else if (dname == "CoordinateSystem") {
            named_[str(c, "the coordinate system's name", d)] = ctm_;
        } else if (dname == "CoordSysTransform") {
            const std::string name = str(c, "the coordinate system's name", d);
            auto it = named_.find(name);
            if (it == named_.end()) {
                std::vector<std::string> names;
                for (auto& kv : named_) names.push_back(kv.first);
                throw Error(d.at(), "CoordSysTransform: no coordinate system named \"" + name + "\"" +
                                        didYouMean(closestMatch(name, names)));
            }
            setTransform(it->second);
        } else if (dname == "ActiveTransform") {
            if (c.atEnd() || c.peek().kind != Token::Word) syntax(c, "StartTime, EndTime or All", d);
            const std::string w = c.t[c.i++].text;
            if (w != "StartTime" && w != "EndTime" && w != "All")
                throw Error(c.t[c.i - 1].loc.str(), "ActiveTransform takes StartTime, EndTime or All, got \"" + w + "\"");
            endTimeOnly_ = w == "EndTime";  // texbake bakes at the start time
        } else if (dname == "AttributeBegin" || dname == "TransformBegin" || dname == "ObjectBegin") {
            stack_.push_back(ctm_);
            materialStack_.push_back(currentMaterial_);
            objectDepth_ += dname == "ObjectBegin";
            skipDirective(c);
        } else if (dname == "AttributeEnd" || dname == "TransformEnd" || dname == "ObjectEnd") {
            if (stack_.empty()) throw Error(d.at(), dname + " without a matching begin");
            ctm_ = stack_.back();
            stack_.pop_back();
            currentMaterial_ = materialStack_.back();
            materialStack_.pop_back();
            objectDepth_ -= dname == "ObjectEnd" && objectDepth_ > 0;
        } else if (dname == "WorldBegin") {
            ctm_ = identity();
            named_["world"] = ctm_;
        } else if (dname == "WorldEnd") {
            sawWorldEnd_ = true;
        } else if (dname == "Camera") {
            Mat4 inv;
            if (invert(ctm_, inv)) named_["camera"] = inv;
            skipDirective(c);
        } else if (dname == "Shape") {
            shape(c, d);
        } else if (std::find(kDirectives.begin(), kDirectives.end(), dname) != kDirectives.end()) {
            skipDirective(c);  // lights, film, ...: nothing a texture bake needs
        } else {
            throw Error(d.str(), "syntax error: unknown directive \"" + dname + "\"" +
                                     didYouMean(closestMatch(dname, kDirectives)));
        }
    }
}

size_t SceneReader::lookupTexture(const Param& p, const std::string& directive) {
    if (p.strs.size() != 1)
        throw Error(p.loc.at(), directive + ": \"texture " + p.name + "\" names one texture, got " +
                                    std::to_string(p.count()) + " values");
    auto it = byName_.find(p.strs[0]);
    if (it == byName_.end()) {
        std::vector<std::string> names;
        for (auto& kv : byName_) names.push_back(kv.first);
        throw Error(p.loc.at(), directive + ": texture \"" + p.strs[0] + "\" is not declared before its use" +
                                    didYouMean(closestMatch(p.strs[0], names)));
    }
    return it->second;
}

void SceneReader::texture(Cursor& c, const Loc& d) {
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
    t.ctm = ctm_;
    checkTextureParams(t);
    byName_[t.name] = textures_.size();  // a later declaration of the name replaces it, as in pbrt-v3
    textures_.push_back(std::move(t));
}

void SceneReader::checkTextureParams(TextureDecl& t) {
    const std::string where = "Texture \"" + t.name + "\"";
    auto cls = classes().find(t.cls);
    if (cls == classes().end()) {
        std::vector<std::string> names;
        for (auto& kv : classes()) names.push_back(kv.first);
        throw Error(t.loc.at(), where + ": unknown texture class \"" + t.cls + "\"" +
                                    didYouMean(closestMatch(t.cls, names)));
    }
    if (t.cls == "ptex")
        throw Error(t.loc.at(), where + ": ptex is not supported: its texels live on the mesh's faces, and texbake "
                                        "bakes synthetic surfaces that have none");
    const ClassSpec& spec = cls->second;
    if (spec.only == 1 && !t.isFloat) throw Error(t.loc.at(), where + ": pbrt's " + t.cls + " is a float texture only");
    if (spec.only == 2 && t.isFloat)
        throw Error(t.loc.at(), where + ": pbrt's " + t.cls + " is a spectrum texture only");
    std::vector<std::pair<std::string, PK>> all = spec.params;
    if (spec.mapping2D) all.insert(all.end(), kMapping2D.begin(), kMapping2D.end());
    for (Param& p : t.params) {
        const std::string full = "\"" + p.type + " " + p.name + "\"";
        auto it = std::find_if(all.begin(), all.end(), [&](auto& kv) { return kv.first == p.name; });
        if (it == all.end()) {
            std::vector<std::string> names;
            for (auto& kv : all) names.push_back(kv.first);
            throw Error(p.loc.at(), where + ": " + t.cls + " has no parameter \"" + p.name + "\"" +
                                        didYouMean(closestMatch(p.name, names)));
        }
        auto wrong = [&](const std::string& expected) {
            throw Error(p.loc.at(), where + ": " + full + " has the wrong type or count: expected " + expected);
        };
        const PK kind = it->second;
        const bool floatValued = kind == PK::FloatTex || (kind == PK::T && t.isFloat);
        if (p.type == "texture" && (kind == PK::T || kind == PK::FloatTex)) {
            p.ref = lookupTexture(p, where);
            const TextureDecl& r = textures_[p.ref];
            if (r.isFloat != floatValued)
                throw Error(p.loc.at(), where + ": \"" + p.name + "\" needs a " + (floatValued ? "float" : "spectrum") +
                                            " texture, and \"" + r.name + "\" is a " +
                                            (r.isFloat ? "float" : "spectrum") + " texture");
            continue;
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
    // Checks whose answer does not depend on the rest of the file.
    if (const Param* p = find(t, "dimension"); p && p->nums[0] != 2 && p->nums[0] != 3)
        throw Error(p->loc.at(), where + ": dimension must be 2 or 3, got " + std::to_string(int(p->nums[0])));
    if (const Param* p = find(t, "aamode"); p && p->strs[0] != "closedform" && p->strs[0] != "none")
        throw Error(p->loc.at(), where + ": aamode must be \"closedform\" or \"none\", got \"" + p->strs[0] + "\"");
    if (const Param* p = find(t, "mapping")) {
        static const std::vector<std::string> kinds = {"uv", "spherical", "cylindrical", "planar"};
        if (std::find(kinds.begin(), kinds.end(), p->strs[0]) == kinds.end())
            throw Error(p->loc.at(), where + ": unknown mapping \"" + p->strs[0] + "\"" +
                                         didYouMean(closestMatch(p->strs[0], kinds)));
    }
    if (const Param* p = find(t, "octaves"); p && (p->nums[0] < 1 || p->nums[0] > 30))
        throw Error(p->loc.at(), where + ": octaves must be in [1, 30]");
    if (const Param* p = find(t, "dir"); p && !(p->nums[0] * p->nums[0] + p->nums[1] * p->nums[1] + p->nums[2] * p->nums[2] > 0))
        throw Error(p->loc.at(), where + ": dir must not be the zero vector");
    if (t.cls == "imagemap") {
        const Param* f = find(t, "filename");
        if (!f) throw Error(t.loc.at(), where + ": imagemap needs \"string filename\"");
        const fs::path img = resolve(f->strs[0], sceneDir_, fs::path(t.loc.file).parent_path());
        std::error_code ec;
        if (!fs::is_regular_file(img, ec))
            throw Error(f->loc.at(), where + ": image \"" + f->strs[0] + "\" not found (looked for " + img.string() + ")");
        if (const Param* p = find(t, "filter")) {
            static const std::vector<std::string> names = {"point", "bilinear", "trilinear", "ewa", "EWA"};
            if (std::find(names.begin(), names.end(), p->strs[0]) == names.end())
                throw Error(p->loc.at(), where + ": unknown filter \"" + p->strs[0] + "\"" +
                                             didYouMean(closestMatch(p->strs[0], names)));
        }
        if (const Param* p = find(t, "wrap")) {
            static const std::vector<std::string> names = {"repeat", "black", "clamp"};
            if (p->strs[0] == "octahedralsphere")
                throw Error(p->loc.at(), where + ": wrap \"octahedralsphere\" is not supported (texbake's image "
                                                 "node wraps repeat, black or clamp)");
            if (std::find(names.begin(), names.end(), p->strs[0]) == names.end())
                throw Error(p->loc.at(), where + ": unknown wrap \"" + p->strs[0] + "\"" +
                                             didYouMean(closestMatch(p->strs[0], names)));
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
        if (height && !textures_[ref].isFloat)
            throw Error(p.loc.at(), where + ": \"" + p.name + "\" needs a float texture, and \"" + textures_[ref].name +
                                        "\" is a spectrum texture");
        m.slots.push_back({p.name, ref});
        m.slotLocs.push_back(p.loc);
    }
    for (auto& other : materials_)
        if (other.name == name) {
            other = std::move(m);  // redefined: the later one is the one pbrt uses
            return;
        }
    materials_.push_back(std::move(m));
}

// ---------------------------------------------------------------- conversion

namespace {

/// Each material type's texture parameters, as pbrt reads them (pbrt-v4's
/// src/pbrt/materials.cpp, pbrt-v3's src/materials/*.cpp: the names their
/// Create functions look up as textures). pbrt-v4 exits on an unknown type
/// and on any parameter its material does not read; pbrt-v3 warns and uses
/// matte — texbake refuses both, as a baked file named after a slot pbrt
/// never reads helps nobody.
const std::map<std::string, std::set<std::string>>& materialSlots(int version) {
    static const std::map<std::string, std::set<std::string>> v4 = [] {
        std::map<std::string, std::set<std::string>> m = {
            {"diffuse", {"reflectance", "sigma"}},
            {"coateddiffuse", {"reflectance", "uroughness", "vroughness", "roughness", "thickness", "g", "albedo"}},
            {"coatedconductor",
             {"interface.uroughness", "interface.vroughness", "interface.roughness", "thickness", "conductor.uroughness",
              "conductor.vroughness", "conductor.roughness", "conductor.eta", "conductor.k", "reflectance", "g",
              "albedo"}},
            {"conductor", {"eta", "k", "reflectance", "uroughness", "vroughness", "roughness"}},
            {"dielectric", {"uroughness", "vroughness", "roughness", "tint"}},
            {"thindielectric", {}},
            {"diffusetransmission", {"reflectance", "transmittance", "sigma"}},
            {"measured", {}},
            {"subsurface", {"sigma_a", "sigma_s", "reflectance", "mfp", "uroughness", "vroughness", "roughness"}},
        };
        for (auto& [type, slots] : m) slots.insert("displacement");
        m["hair"] = {"sigma_a", "color", "eumelanin", "pheomelanin", "eta", "beta_m", "beta_n", "alpha"};
        m["mix"] = {"amount"};
        m["interface"] = {};
        m["none"] = {};
        m[""] = {};
        return m;
    }();
    static const std::map<std::string, std::set<std::string>> v3 = [] {
        std::map<std::string, std::set<std::string>> m = {
            {"matte", {"Kd", "sigma"}},
            {"plastic", {"Kd", "Ks", "roughness"}},
            {"metal", {"eta", "k", "roughness", "uroughness", "vroughness"}},
            {"mirror", {"Kr"}},
            {"glass", {"Kr", "Kt", "index", "eta", "uroughness", "vroughness"}},
            {"translucent", {"Kd", "Ks", "reflect", "transmit", "roughness"}},
            {"uber", {"Kd", "Ks", "Kr", "Kt", "roughness", "uroughness", "vroughness", "index", "eta", "opacity"}},
            {"substrate", {"Kd", "Ks", "uroughness", "vroughness"}},
            {"subsurface", {"sigma_a", "sigma_s", "Kr", "Kt", "uroughness", "vroughness"}},
            {"kdsubsurface", {"Kd", "mfp", "Kr", "Kt", "uroughness", "vroughness"}},
            {"disney",
             {"color", "metallic", "eta", "roughness", "speculartint", "anisotropic", "sheen", "sheentint", "clearcoat",
              "clearcoatgloss", "spectrans", "scatterdistance", "flatness", "difftrans"}},
            {"fourier", {}},
        };
        for (auto& [type, slots] : m) slots.insert("bumpmap");
        m["hair"] = {"sigma_a", "color", "eumelanin", "pheomelanin", "eta", "beta_m", "beta_n", "alpha"};
        m["mix"] = {"amount"};
        m["none"] = {};
        m[""] = {};
        return m;
    }();
    return version >= 4 ? v4 : v3;
}

}  // namespace

void SceneReader::checkMaterials() const {
    const auto& known = materialSlots(version_);
    const std::string v = "pbrt-v" + std::to_string(version_);
    for (const MaterialDecl& m : materials_) {
        const std::string where = "material \"" + m.name + "\"";
        auto it = known.find(m.type);
        if (it == known.end()) {
            std::vector<std::string> types;
            for (auto& [t, slots] : known)
                if (!t.empty()) types.push_back(t);
            const auto& other = materialSlots(version_ >= 4 ? 3 : 4);
            std::string hint = didYouMean(closestMatch(m.type, types));
            if (hint.empty() && other.count(m.type))
                hint = version_ >= 4 ? " (a pbrt-v3 material; texbake reads a file as pbrt-v3 when it has WorldEnd)"
                                     : " (a pbrt-v4 material; a pbrt-v3 file has WorldEnd)";
            throw Error(m.typeLoc.at(), where + ": unknown " + v + " material type \"" + m.type + "\"" + hint);
        }
        for (size_t k = 0; k < m.slots.size(); ++k) {
            const std::string& slot = m.slots[k].first;
            if (it->second.count(slot)) continue;
            std::vector<std::string> names(it->second.begin(), it->second.end());
            std::string hint = names.empty() ? std::string(" (it takes none)") : didYouMean(closestMatch(slot, names));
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

json SceneReader::value(const TextureDecl& t, const std::string& name, PK kind, const json& def, json& nodes) {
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

json matrixJson(const Mat4& m) {
    json a = json::array();
    for (auto& row : m)
        for (double x : row) a.push_back(x);
    return a;
}

json SceneReader::mapping2D(const TextureDecl& t) {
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
    Mat4 texFromWorld = identity();
    if ((kind != "planar" || version_ >= 4) && !invert(t.ctm, texFromWorld))
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": its transform is singular (a Scale by 0?)");
    texFromWorld = mul(texFromWorld, objectToWorld_);  // baked over an analytic shape: its points in world space
    if (kind == "spherical" || kind == "cylindrical") {
        if (!isIdentity(texFromWorld)) m["transform"] = json::array({{{"matrix", matrixJson(texFromWorld)}}});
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
                    for (int k = 0; k < 3; ++k) w[size_t(j)] += texFromWorld[size_t(k)][size_t(j)] * v[size_t(k)];
                for (int k = 0; k < 3; ++k) delta += v[size_t(k)] * texFromWorld[size_t(k)][3];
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

json SceneReader::mapping3D(const TextureDecl& t) {
    projected_.push_back(t.name + " (3D)");
    Mat4 m = t.ctm;
    if (version_ >= 4 && !invert(t.ctm, m))
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": its transform is singular (a Scale by 0?)");
    if (m[3][0] != 0 || m[3][1] != 0 || m[3][2] != 0 || m[3][3] != 1)
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": its transform is projective; texbake's texture spaces are affine");
    m = mul(m, objectToWorld_);  // baked over an analytic shape: its points in world space
    json j = {{"type", "mapping"}, {"kind", "solid"}};
    if (!isIdentity(m)) j["transform"] = json::array({{{"matrix", matrixJson(m)}}});
    return j;
}

std::string SceneReader::nodeFor(size_t index, json& nodes) {
    if (!textures_[index].node.empty()) return textures_[index].node;
    const TextureDecl& t = textures_[index];
    struct Depth {
        int& d;
        explicit Depth(int& x) : d(++x) {}
        ~Depth() { --d; }
    } depth(nesting_);
    if (nesting_ > 256)
        throw Error(t.loc.at(), "Texture \"" + t.name + "\": textures nest more than 256 deep");
    json n;
    const bool f = t.isFloat;
    const json zero = f ? json(0.0) : json::array({0, 0, 0}), one = f ? json(1.0) : json::array({1, 1, 1});
    auto T = [&](const char* name, const json& def) { return value(t, name, PK::T, def, nodes); };
    auto num = [&](const char* name, double def) { return value(t, name, PK::Float, def, nodes); };
    const std::string& c = t.cls;
    const std::string noteDots =
        "pbrt's dots draw the texture named \"inside\" between the dots and \"outside\" in them (pbrt passes "
        "them to its constructor swapped); the graph's dots reproduce what pbrt draws";
    if (c == "constant") {
        n = {{"type", "constant"}, {"value", T("value", one)}};
    } else if (c == "scale") {
        if (find(t, "tex") || find(t, "scale"))  // pbrt-v4
            n = {{"type", "scale"}, {"tex1", T("tex", one)}, {"tex2", value(t, "scale", PK::FloatTex, 1.0, nodes)}};
        else
            n = {{"type", "scale"}, {"tex1", T("tex1", one)}, {"tex2", T("tex2", one)}};
    } else if (c == "mix") {
        n = {{"type", "mix"}, {"tex1", T("tex1", zero)}, {"tex2", T("tex2", one)},
             {"amount", value(t, "amount", PK::FloatTex, 0.5, nodes)}};
    } else if (c == "directionmix") {
        // pbrt-v4: dir is in the texture's space; renderFromTexture takes it to the surface's.
        std::array<double, 3> d{0, 1, 0};
        if (const Param* p = find(t, "dir")) d = {p->nums[0], p->nums[1], p->nums[2]};
        std::array<double, 3> w{};
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) w[size_t(j)] += t.ctm[size_t(j)][size_t(k)] * d[size_t(k)];
        if (!(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] > 0))
            throw Error(t.loc.at(), "Texture \"" + t.name + "\": dir becomes the zero vector in world space");
        if (!isIdentity(objectToWorld_)) {  // into the shape's space: Lᵀw, L a similarity (s·R), so the direction R⁻¹w
            std::array<double, 3> o{};
            for (int j = 0; j < 3; ++j)
                for (int k = 0; k < 3; ++k) o[size_t(j)] += objectToWorld_[size_t(k)][size_t(j)] * w[size_t(k)];
            w = o;
        }
        n = {{"type", "directionmix"}, {"tex1", T("tex1", zero)}, {"tex2", T("tex2", one)}, {"dir", w}};
    } else if (c == "bilerp") {
        n = {{"type", "bilerp"}, {"mapping", mapping2D(t)}, {"v00", T("v00", zero)}, {"v01", T("v01", one)},
             {"v10", T("v10", zero)}, {"v11", T("v11", one)}};
    } else if (c == "checkerboard") {
        const Param* dim = find(t, "dimension");
        const bool three = dim && dim->nums[0] == 3;
        n = {{"type", "checkerboard"}, {"tex1", T("tex1", one)}, {"tex2", T("tex2", zero)}};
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
    } else if (c == "dots") {
        n = {{"type", "dots"}, {"mapping", mapping2D(t)}, {"variant", "pbrt"},
             {"inside", T("outside", zero)}, {"outside", T("inside", one)}};
        note(noteDots);
    } else if (c == "fbm" || c == "wrinkled") {
        n = {{"type", c}, {"mapping", mapping3D(t)}, {"variant", "pbrt"}, {"octaves", value(t, "octaves", PK::Int, 8, nodes)},
             {"roughness", num("roughness", 0.5)}};
    } else if (c == "windy") {
        n = {{"type", "windy"}, {"mapping", mapping3D(t)}, {"variant", "pbrt"}};
    } else if (c == "marble") {
        n = {{"type", "marble"}, {"mapping", mapping3D(t)}, {"variant", "pbrt"}, {"octaves", value(t, "octaves", PK::Int, 8, nodes)},
             {"roughness", num("roughness", 0.5)}, {"scale", num("scale", 1)}, {"variation", num("variation", 0.2)}};
    } else if (c == "uv") {
        n = {{"type", "uv"}, {"mapping", mapping2D(t)}};
    } else if (c == "imagemap") {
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
            if (find(t, k)) n[k] = num(k, 0);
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
    }
    if (n.contains("mapping") && (n["mapping"] == json{{"type", "mapping"}, {"kind", "uv"}} ||
                                   n["mapping"] == json{{"type", "mapping"}, {"kind", "solid"}}))
        n.erase("mapping");  // the default mapping
    const std::string name = uniqueNode(t.name);
    textures_[index].node = name;
    nodes[name] = std::move(n);
    return name;
}

PbrtImport SceneReader::finish(const fs::path& scene) {
    PbrtImport out;
    version_ = opt_.version ? opt_.version : (sawWorldEnd_ ? 3 : 4);
    out.version = version_;
    checkMaterials();
    // Which materials.
    std::vector<const MaterialDecl*> chosen;
    if (opt_.materials.empty()) {
        for (auto& m : materials_) chosen.push_back(&m);
    } else {
        std::vector<std::string> names;
        for (auto& m : materials_) names.push_back(m.name);
        for (const std::string& want : opt_.materials) {
            auto it = std::find_if(materials_.begin(), materials_.end(), [&](auto& m) { return m.name == want; });
            if (it == materials_.end())
                throw Error("--material " + want, "the scene has no material of that name" +
                                                      didYouMean(closestMatch(want, names)));
            chosen.push_back(&*it);
        }
    }
    // The surface: where every shape that wears a chosen material is one
    // and the same full sphere or cylinder (its transform a similarity, not
    // placed by an object instance), the graph bakes over that shape's
    // (u, v) — what pbrt shades — and the textures' maps see its points in
    // world space; anywhere else, the flat square.
    json surface;
    std::string surfaceNote;
    {
        std::set<std::string> wanted;
        for (const MaterialDecl* m : chosen) wanted.insert(m->name);
        std::vector<const ShapeUse*> uses;
        for (const ShapeUse& u : shapeUses_)
            if (wanted.count(u.material)) uses.push_back(&u);
        auto analytic = [](const ShapeUse& u) {
            if (u.inObject || std::abs(u.phimax - 360) > 1e-9 || !(u.radius > 0) || !std::isfinite(u.radius)) return false;
            if (u.type == "sphere") return (!u.zminGiven || u.zmin <= -u.radius) && (!u.zmaxGiven || u.zmax >= u.radius);
            return u.type == "cylinder" && std::isfinite(u.zmin) && std::isfinite(u.zmax) && u.zmin != u.zmax;
        };
        auto similarity = [](const Mat4& m) {  // LᵀL = s²·I
            double g[3][3], s2 = 0;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    g[i][j] = 0;
                    for (int k = 0; k < 3; ++k) g[i][j] += m[size_t(k)][size_t(i)] * m[size_t(k)][size_t(j)];
                }
            s2 = (g[0][0] + g[1][1] + g[2][2]) / 3;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    if (std::abs(g[i][j] - (i == j ? s2 : 0.0)) > 1e-9 * s2) return false;
            return s2 > 0 && m[3][0] == 0 && m[3][1] == 0 && m[3][2] == 0 && m[3][3] == 1;
        };
        bool one = !uses.empty();
        for (const ShapeUse* u : uses) {
            const ShapeUse& f = *uses[0];
            one = one && analytic(*u) && similarity(u->ctm) && u->type == f.type && u->radius == f.radius &&
                  (u->type == "sphere" || (u->zmin == f.zmin && u->zmax == f.zmax)) && u->ctm == f.ctm;
        }
        if (one) {
            const ShapeUse& u = *uses[0];
            surface = u.type == "sphere" ? json{{"shape", "sphere"}, {"radius", u.radius}}
                                         : json{{"shape", "cylinder"}, {"radius", u.radius}, {"zmin", u.zmin}, {"zmax", u.zmax}};
            objectToWorld_ = u.ctm;
            surfaceNote = "baked over the " + u.type + " of " + u.loc.str() + " that wears " +
                          (chosen.size() == 1 ? "the material" : "every chosen material") +
                          ": its (u, v), its points in world space, as pbrt shades it";
        }
    }
    json nodes = json::object(), outputs = json::array();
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
        const size_t before = outputs.size();
        if (height) {
            outputs.push_back({{"node", node}, {"file", uniqueFile(stem, ".exr")}, {"dtype", "float"}});
            const std::string nm = uniqueNode(node + "-normal");
            nodes[nm] = {{"type", "normalmap"}, {"height", node}};
            outputs.push_back({{"node", nm}, {"file", uniqueFile(stem, ".normal.png")}});
        } else if (textures_[tex].isFloat) {
            outputs.push_back({{"node", node}, {"file", uniqueFile(stem, ".png")}, {"dtype", "uint16"},
                               {"encoding", "linear"}});
        } else {
            outputs.push_back({{"node", node}, {"file", uniqueFile(stem, ".png")}});
        }
        for (size_t k = before; k < outputs.size(); ++k)
            out.slots.push_back({material, slot, textures_[tex].name, outputs[k]["file"].get<std::string>()});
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
            outputs.push_back({{"node", nm}, {"file", file}, {"encoding", "linear"}});
            out.slots.push_back({m->name, "normalmap", m->normalMap, file});
        }
    }
    // Textures reached through others count as used too.
    for (size_t i = 0; i < textures_.size(); ++i)
        if (!textures_[i].node.empty()) used.insert(i);
    // Shape textures (alpha cut-outs): not a material's, not unused either;
    // baked with --all as SHAPE.alpha.png.
    std::set<size_t> onShapes;
    for (const ShapeTexture& st : shapeTextures_) {
        onShapes.insert(st.texture);
        if (used.count(st.texture)) continue;
        out.shapeTextures.push_back(st.shape + "." + st.slot + " (" + textures_[st.texture].name + ")");
        if (opt_.all) addOutputs(sanitize(st.shape, "_-.") + "." + st.slot, st.texture, false, st.shape, st.slot);
    }
    for (size_t i = 0; i < textures_.size(); ++i) {
        if (used.count(i) || onShapes.count(i) || byName_[textures_[i].name] != i) continue;
        out.unreferenced.push_back(textures_[i].name);
        if (opt_.all) addOutputs("texture." + sanitize(textures_[i].name, "_-."), i, false, "", "texture." + textures_[i].name);
    }
    if (outputs.empty())
        throw Error(scene.string(), std::string(materials_.empty() ? "the scene declares no material"
                                                                   : "no selected material uses a texture") +
                                        ": nothing to bake" + (textures_.empty() ? "" : " (--all bakes every texture)"));
    if (!surfaceNote.empty()) note(surfaceNote);
    if (!projected_.empty() && surface.is_null()) {
        std::string names;
        for (const std::string& n : projected_) names += (names.empty() ? "" : ", ") + n;
        note(std::to_string(projected_.size()) + (projected_.size() == 1 ? " texture maps" : " textures map") +
             " the object's points, not its (u, v): " + names +
             "; baked over the flat square's points (u, v, 0), one slice of each, where pbrt shades them over the "
             "object's geometry, which texbake does not read (it does for one full sphere or cylinder)");
    }
    std::string description = "Imported from " + scene.filename().string() + " by texbake import-pbrt (pbrt-v" +
                              std::to_string(version_) + " semantics): one output per material texture slot, baked "
                              "over the flat (u, v) square, or the analytic shape a note names.";
    for (auto& n : notes_) description += " Note: " + n + ".";
    out.notes = notes_;
    out.graph = {{"version", 1}, {"description", description}, {"resolution", {opt_.width, opt_.height}}};
    if (!surface.is_null()) out.graph["surface"] = surface;
    out.graph["nodes"] = nodes;
    out.graph["outputs"] = outputs;
    return out;
}

}  // namespace

PbrtImport importPbrt(const std::filesystem::path& scene, const PbrtImportOptions& options) {
    SceneReader reader(options, scene);
    reader.readFile(scene, 0, nullptr);
    return reader.finish(scene);
}

PbrtImport importPbrtText(const std::string& text, const std::filesystem::path& name,
                          const PbrtImportOptions& options) {
    SceneReader reader(options, name);
    reader.readText(text, name, 0);
    return reader.finish(name);
}

}  // namespace texbake
