#pragma once
// The reading phase of import-pbrt: a scene's files, Include and Import
// followed, as a SceneFile. Each directive is a row of a table (reader.cpp)
// that names its handler; the transform and material state the directives
// change is a GraphicsState, saved and restored by the Begin/End pairs.
// Textures are checked as they are declared (class, parameters, values,
// image files); what depends on the whole file (the pbrt version, which
// materials are baked) is the conversion's (pbrt/convert.h).

#include <map>
#include <set>
#include <string>
#include <vector>

#include "pbrt/classes.h"
#include "pbrt/scene.h"

namespace texbake::pbrt {

class SceneReader {
  public:
    /// `sceneDir`: the main file's folder, where Include files and images are
    /// looked for first; `maxFileBytes`: the largest file read.
    SceneReader(fs::path sceneDir, long long maxFileBytes)
        : sceneDir_(std::move(sceneDir)), maxFileBytes_(maxFileBytes) {}

    /// Reads `file`; `from` is the Include that names it (for messages).
    void readFile(const fs::path& file, int depth, const Loc* from);
    /// `file` names the text in messages; its folder resolves Include.
    void readText(const std::string& text, const fs::path& file, int depth);
    /// What was read.
    SceneFile take() { return std::move(scene_); }

    struct Cursor {
        const std::vector<Token>& t;
        size_t i = 0;
        bool atEnd() const { return i >= t.size(); }
        const Token& peek() const { return t[i]; }
    };
    /// A directive's handler: the cursor after the directive's name, its
    /// location and name.
    using Handler = void (SceneReader::*)(Cursor&, const Loc&, const std::string&);

  private:
    /// What the directives change and Attribute/Transform/ObjectBegin save.
    struct GraphicsState {
        Transform ctm = Transform{};
        std::string material;  ///< NamedMaterial's, or a Material directive's own
    };

    static const std::map<std::string, Handler>& directives();

    [[noreturn]] void syntax(const Cursor& c, const std::string& what, const Loc& directive) const;
    std::string str(Cursor& c, const std::string& what, const Loc& d);
    std::vector<double> numbers(Cursor& c, size_t n, const std::string& what, const Loc& d);
    static bool isBool(const Token& t) { return t.kind == Token::Word && (t.text == "true" || t.text == "false"); }
    std::vector<Param> params(Cursor& c, const Loc& d);
    void note(const std::string& n);

    // The directives (reader.cpp's table).
    void skip(Cursor& c, const Loc& d, const std::string& name);
    void texture(Cursor& c, const Loc& d, const std::string& name);
    void materialDirective(Cursor& c, const Loc& d, const std::string& name);
    void namedMaterial(Cursor& c, const Loc& d, const std::string& name);
    void makeNamedMaterial(Cursor& c, const Loc& d, const std::string& name);
    void include(Cursor& c, const Loc& d, const std::string& name);
    void identityDirective(Cursor& c, const Loc& d, const std::string& name);
    void translateDirective(Cursor& c, const Loc& d, const std::string& name);
    void scaleDirective(Cursor& c, const Loc& d, const std::string& name);
    void rotateDirective(Cursor& c, const Loc& d, const std::string& name);
    void lookAt(Cursor& c, const Loc& d, const std::string& name);
    void matrix(Cursor& c, const Loc& d, const std::string& name);
    void coordinateSystem(Cursor& c, const Loc& d, const std::string& name);
    void coordSysTransform(Cursor& c, const Loc& d, const std::string& name);
    void activeTransform(Cursor& c, const Loc& d, const std::string& name);
    void begin(Cursor& c, const Loc& d, const std::string& name);
    void end(Cursor& c, const Loc& d, const std::string& name);
    void worldBegin(Cursor& c, const Loc& d, const std::string& name);
    void worldEnd(Cursor& c, const Loc& d, const std::string& name);
    void camera(Cursor& c, const Loc& d, const std::string& name);
    void shape(Cursor& c, const Loc& d, const std::string& name);

    void transformBy(const Transform& m) {
        if (!endTimeOnly_) state_.ctm = state_.ctm * m;
    }
    void setTransform(const Transform& m) {
        if (!endTimeOnly_) state_.ctm = m;
    }
    void material(const std::string& name, const std::string& type, const std::vector<Param>& ps, const Loc& d);
    void checkTextureParams(TextureDecl& t);
    void checkParam(const TextureDecl& t, const std::vector<std::pair<std::string, PK>>& all, Param& p);
    void checkValues(const TextureDecl& t) const;
    void checkImagemap(const TextureDecl& t) const;
    size_t lookupTexture(const Param& p, const std::string& directive);

    fs::path sceneDir_;
    long long maxFileBytes_;
    SceneFile scene_;
    GraphicsState state_;
    std::vector<GraphicsState> stack_;
    std::map<std::string, Transform> named_;
    bool endTimeOnly_ = false;
    int objectDepth_ = 0;  ///< inside ObjectBegin: shapes placed by instances, their transform unknown here
    int shapes_ = 0, anonymous_ = 0;
    fs::path file_;  ///< the file being read (Include resolves beside it)
    int depth_ = 0;  ///< its Include depth
    std::set<std::string> noteSeen_;
};

}  // namespace texbake::pbrt
